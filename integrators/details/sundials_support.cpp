#include <bbfem/integrators/details/sundials_support.hpp>

#include <bbfem/util/timer.hpp>

#include <arkode/arkode_arkstep.h>
#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <sstream>
#include <string>

namespace bbfem::sundials {

void check(int flag, const char* function) {
  if (flag < 0) throw std::runtime_error(std::string(function) + " failed with flag " + std::to_string(flag));
}

void ContextDeleter::operator()(SUNContext c) const { SUNContext_Free(&c); }
void VectorDeleter::operator()(N_Vector v) const { N_VDestroy(v); }
void MatrixDeleter::operator()(SUNMatrix A) const { SUNMatDestroy(A); }
void LinearSolverDeleter::operator()(SUNLinearSolver S) const { SUNLinSolFree(S); }
void NonlinearSolverDeleter::operator()(SUNNonlinearSolver S) const { SUNNonlinSolFree(S); }
void IdaMemDeleter::operator()(void* mem) const { IDAFree(&mem); }
void ArkodeMemDeleter::operator()(void* mem) const { ARKStepFree(&mem); }

Context make_context() {
  SUNContext c = nullptr;
  check(SUNContext_Create(nullptr, &c), "SUNContext_Create");
  return Context(c);
}

Vector make_vector(long n, SUNContext context) {
  Vector v(check_created(N_VNew_Serial(n, context), "N_VNew_Serial"));
  N_VConst(0.0, v.get());
  return v;
}

Eigen::Map<Eigen::VectorXd> view(N_Vector v) {
  return Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(v), static_cast<Eigen::Index>(N_VGetLength(v)));
}

void CallbackGuard::rethrow_if_any() {
  if (!error_) return;
  std::exception_ptr e = error_;
  error_ = nullptr;
  std::rethrow_exception(e);
}

void CallbackGuard::note_recoverable(const char* what) noexcept {
  ++recoverable_failures_;
  try {
    last_recoverable_ = what;
  } catch (...) {
  }
}

void ErrorMessage::handler(int error_code, const char* module, const char* function, char* msg,
                           void* user_data) noexcept {
  try {
    auto* self = static_cast<ErrorMessage*>(user_data);
    self->text = std::string(module ? module : "") + " " + (function ? function : "") + ": " + (msg ? msg : "");
    if (error_code > 0) self->text += " (warning)";
  } catch (...) {
  }
}

void require_finite(const Eigen::Ref<const Eigen::VectorXd>& y) {
  if (!y.allFinite()) throw RecoverableError("the state is not finite");
}

void require_inverted_at_most(const MechanicalSystem& system, int max_inverted) {
  const int inverted = system.counters().last_inverted;
  if (max_inverted >= 0 && inverted > max_inverted)
    throw RecoverableError(std::to_string(inverted) + " inverted elements (at most " + std::to_string(max_inverted) +
                           " allowed)");
}

std::string solve_failure(const char* function, int flag, const std::string& flag_name, double t,
                          const IntegratorSummary& st, const ErrorMessage& message, const CallbackGuard& guard) {
  std::ostringstream s;
  s << function << " failed with flag " << flag << " (" << flag_name << ") at t = " << t << ", after " << st.steps
    << " steps, " << st.newton_iterations << " Newton iterations, " << st.convergence_failures
    << " convergence failures, " << st.error_test_failures << " error-test failures";
  if (!message.text.empty()) s << ": " << message.text;
  if (!guard.last_recoverable().empty())
    s << "; " << guard.recoverable_failures() << " recoverable callback failures, the last: "
      << guard.last_recoverable();
  return s.str();
}

double damping_work(MechanicalSystem& system, double a, double b,
                    const std::function<void(double, N_Vector)>& dense, N_Vector y) {
  if (!(b > a)) return 0;
  // Gauss-Legendre on [-1, 1]: nodes 0, +-sqrt(3/5), weights 8/9, 5/9.
  static const double node = std::sqrt(0.6);
  const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
  const long n = N_VGetLength(y) / 2;
  double sum = 0;
  for (const auto& [x, w] : {std::pair{-node, 5.0 / 9}, std::pair{0.0, 8.0 / 9}, std::pair{node, 5.0 / 9}}) {
    dense(mid + half * x, y);
    const auto yv = view(y);
    sum += w * system.dissipation_power(yv.head(n), yv.tail(n));
  }
  return half * sum;
}

// ---- The timed KLU ----

namespace {

struct TimedKlu {
  SUNLinearSolver klu = nullptr;
  LinearSolverTimes* times = nullptr;
};

TimedKlu& timed(SUNLinearSolver S) { return *static_cast<TimedKlu*>(S->content); }

SUNLinearSolver_Type timed_type(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID timed_id(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int timed_initialize(SUNLinearSolver S) { return SUNLinSolInitialize(timed(S).klu); }

int timed_setup(SUNLinearSolver S, SUNMatrix A) {
  Timer t;
  const int flag = SUNLinSolSetup(timed(S).klu, A);
  timed(S).times->seconds_setup += t.seconds();
  ++timed(S).times->setups;
  return flag;
}

int timed_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, realtype tol) {
  Timer t;
  const int flag = SUNLinSolSolve(timed(S).klu, A, x, b, tol);
  timed(S).times->seconds_solve += t.seconds();
  ++timed(S).times->solves;
  return flag;
}

sunindextype timed_last_flag(SUNLinearSolver S) { return SUNLinSolLastFlag(timed(S).klu); }
int timed_space(SUNLinearSolver S, long* real_words, long* int_words) {
  return SUNLinSolSpace(timed(S).klu, real_words, int_words);
}

int timed_free(SUNLinearSolver S) {
  if (!S) return SUNLS_SUCCESS;
  if (S->content) {
    SUNLinSolFree(timed(S).klu);
    delete static_cast<TimedKlu*>(S->content);
    S->content = nullptr;
  }
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}

}  // namespace

LinearSolverPtr make_timed_klu(N_Vector y, SUNMatrix A, KluOrdering ordering, SUNContext context,
                               LinearSolverTimes* times) {
  LinearSolverPtr klu(check_created(SUNLinSol_KLU(y, A, context), "SUNLinSol_KLU"));
  // KLU's ordering codes: 0 AMD, 1 COLAMD (SUNLinSol_KLU's default), 2 natural.
  check(SUNLinSol_KLUSetOrdering(klu.get(), ordering == KluOrdering::amd ? 0 : 1), "SUNLinSol_KLUSetOrdering");
  LinearSolverPtr S(check_created(SUNLinSolNewEmpty(context), "SUNLinSolNewEmpty"));
  S->ops->gettype = timed_type;
  S->ops->getid = timed_id;
  S->ops->initialize = timed_initialize;
  S->ops->setup = timed_setup;
  S->ops->solve = timed_solve;
  S->ops->lastflag = timed_last_flag;
  S->ops->space = timed_space;
  S->ops->free = timed_free;
  S->content = new TimedKlu{klu.release(), times};
  return S;
}

// ---- BlockPattern ----

BlockPattern::BlockPattern(const CscMatrix& P, bool coupled)
    : n_(P.n), coupled_(coupled), pattern_col_start_(P.col_start) {
  const int n = n_;
  col_start_.assign(2 * n + 1, 0);
  row_index_.clear();
  row_index_.reserve(2 * n + (coupled ? 2 : 1) * static_cast<std::size_t>(P.nonzeros()));
  const auto lower_block = [&](int j) {  // rows n + P's rows of column j
    for (int k = P.col_start[j]; k < P.col_start[j + 1]; ++k) row_index_.push_back(n + P.row_index[k]);
  };
  for (int j = 0; j < n; ++j) {  // u columns: a I over c K
    col_start_[j] = static_cast<sunindextype>(row_index_.size());
    row_index_.push_back(j);
    if (coupled) lower_block(j);
  }
  for (int j = 0; j < n; ++j) {  // v columns: b I over B
    col_start_[n + j] = static_cast<sunindextype>(row_index_.size());
    if (coupled) row_index_.push_back(j);
    lower_block(j);
  }
  col_start_[2 * n] = static_cast<sunindextype>(row_index_.size());
}

Matrix BlockPattern::make_matrix(SUNContext context) const {
  Matrix A(check_created(SUNSparseMatrix(2 * n_, 2 * n_, nonzeros(), CSC_MAT, context), "SUNSparseMatrix"));
  std::copy(col_start_.begin(), col_start_.end(), SM_INDEXPTRS_S(A.get()));
  std::copy(row_index_.begin(), row_index_.end(), SM_INDEXVALS_S(A.get()));
  std::fill_n(SM_DATA_S(A.get()), nonzeros(), 0.0);
  return A;
}

void BlockPattern::write(double a, double b, double c, const CscMatrix* K, const CscMatrix& B, SUNMatrix A) const {
  if (SM_NNZ_S(A) < nonzeros() || SM_COLUMNS_S(A) != 2 * n_ || SM_SPARSETYPE_S(A) != CSC_MAT)
    throw std::logic_error("BlockPattern::write: the matrix does not have this pattern");
  if (B.nonzeros() != pattern_col_start_.back())
    throw std::logic_error("BlockPattern::write: B does not have the model's pattern");
  if (coupled_ && (!K || K->nonzeros() != B.nonzeros()))
    throw std::logic_error("BlockPattern::write: K is missing or has another pattern");
  std::copy(col_start_.begin(), col_start_.end(), SM_INDEXPTRS_S(A));
  std::copy(row_index_.begin(), row_index_.end(), SM_INDEXVALS_S(A));
  double* x = SM_DATA_S(A);
  const int n = n_;
  const int* Pc = pattern_col_start_.data();
  for (int j = 0; j < n; ++j) {
    double* out = x + col_start_[j];
    *out++ = a;
    if (coupled_)
      for (int k = Pc[j]; k < Pc[j + 1]; ++k) *out++ = c * K->values[k];
  }
  for (int j = 0; j < n; ++j) {
    double* out = x + col_start_[n + j];
    if (coupled_) *out++ = b;
    std::copy(B.values.begin() + Pc[j], B.values.begin() + Pc[j + 1], out);
  }
}

Eigen::MatrixXd to_dense(SUNMatrix A) {
  if (SUNMatGetID(A) != SUNMATRIX_SPARSE || SM_SPARSETYPE_S(A) != CSC_MAT)
    throw std::invalid_argument("to_dense: expected a CSC sparse matrix");
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(SM_ROWS_S(A), SM_COLUMNS_S(A));
  const sunindextype* p = SM_INDEXPTRS_S(A);
  const sunindextype* r = SM_INDEXVALS_S(A);
  const double* x = SM_DATA_S(A);
  for (sunindextype j = 0; j < SM_COLUMNS_S(A); ++j)
    for (sunindextype k = p[j]; k < p[j + 1]; ++k) D(r[k], j) += x[k];
  return D;
}

}  // namespace bbfem::sundials
