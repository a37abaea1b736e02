#include <bbfem/integrators/details/condensed_newton.hpp>

#include <bbfem/fem/matrix_properties.hpp>

#include <nvector/nvector_serial.h>

namespace bbfem::sundials {

namespace {

CondensedNewton& seam_of(SUNMatrix A) { return *static_cast<CondensedNewton*>(A->content); }
CondensedNewton& seam_of(SUNLinearSolver S) { return *static_cast<CondensedNewton*>(S->content); }

// ---- The custom SUNMatrix: a handle on the seam, values held elsewhere ----

SUNMatrix_ID matrix_id(SUNMatrix) { return SUNMATRIX_CUSTOM; }

SUNMatrix new_handle(CondensedNewton* seam, SUNContext context);

SUNMatrix matrix_clone(SUNMatrix A) { return new_handle(&seam_of(A), A->sunctx); }

void matrix_destroy(SUNMatrix A) {
  if (!A) return;
  A->content = nullptr;  // the seam is not the handle's to free
  SUNMatFreeEmpty(A);
}

// The values live in the system and the seam: SUNDIALS' clear-and-fill and
// its copy into M_lu have nothing to do.
int matrix_zero(SUNMatrix) { return 0; }
int matrix_copy(SUNMatrix, SUNMatrix) { return 0; }

int matrix_matvec(SUNMatrix A, N_Vector x, N_Vector y) {
  seam_of(A).multiply(N_VGetArrayPointer(x), N_VGetArrayPointer(y));
  return 0;
}

int matrix_space(SUNMatrix, long* real_words, long* int_words) {
  *real_words = 0;
  *int_words = 0;
  return 0;
}

SUNMatrix new_handle(CondensedNewton* seam, SUNContext context) {
  SUNMatrix A = SUNMatNewEmpty(context);
  if (!A) return nullptr;
  A->ops->getid = matrix_id;
  A->ops->clone = matrix_clone;
  A->ops->destroy = matrix_destroy;
  A->ops->zero = matrix_zero;
  A->ops->copy = matrix_copy;
  A->ops->matvec = matrix_matvec;
  A->ops->space = matrix_space;
  A->content = seam;
  return A;
}

// ---- The custom SUNLinearSolver (matrix-based: SUNLINEARSOLVER_DIRECT) ----

SUNLinearSolver_Type solver_type(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID solver_id(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int solver_initialize(SUNLinearSolver) { return SUNLS_SUCCESS; }

int solver_free(SUNLinearSolver S) {
  if (!S) return SUNLS_SUCCESS;
  S->content = nullptr;
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}

}  // namespace

namespace {

/// Runs body in the guard and maps its verdict onto SUNLinearSolver flags.
template <typename F>
int guarded(CallbackGuard& guard, F&& body) {
  const int verdict = guard.run([&] {
    try {
      body();
    } catch (const SolverError& e) {
      throw RecoverableError(std::string("the effective matrix could not be factored: ") + e.what());
    }
  });
  return verdict == 0 ? SUNLS_SUCCESS : verdict > 0 ? SUNLS_LUFACT_FAIL : SUNLS_PACKAGE_FAIL_UNREC;
}

}  // namespace

CondensedNewton::CondensedNewton(MechanicalSystem& system, NewtonForm form, const CscMatrix& K,
                                 std::unique_ptr<LinearSolver> solver, CallbackGuard& guard, SUNContext context)
    : system_(system), form_(form), K_(K), solver_(std::move(solver)), guard_(guard), n_(system.size()) {
  if (!solver_) throw std::logic_error("CondensedNewton: no linear solver");
  matrix_.reset(check_created(new_handle(this, context), "SUNMatNewEmpty"));
  linear_solver_.reset(check_created(SUNLinSolNewEmpty(context), "SUNLinSolNewEmpty"));
  SUNLinearSolver S = linear_solver_.get();
  S->ops->gettype = solver_type;
  S->ops->getid = solver_id;
  S->ops->initialize = solver_initialize;
  S->ops->free = solver_free;
  // Setup and solve run inside the integrator's CallbackGuard: a singular
  // A is a recoverable failure (SUNDIALS retries with a smaller step, as
  // with its own KLU's SUNLS_LUFACT_FAIL); anything else is stored and
  // rethrown after the SUNDIALS call.
  S->ops->setup = [](SUNLinearSolver s, SUNMatrix) -> int {
    CondensedNewton& self = seam_of(s);
    return guarded(self.guard_, [&] { self.setup(); });
  };
  S->ops->solve = [](SUNLinearSolver s, SUNMatrix, N_Vector x, N_Vector b, realtype) -> int {
    CondensedNewton& self = seam_of(s);
    return guarded(self.guard_, [&] { self.solve(N_VGetArrayPointer(b), N_VGetArrayPointer(x)); });
  };
  S->content = this;
}

CondensedNewton::~CondensedNewton() = default;

void CondensedNewton::setup() {
  const double c = pending_;
  ++setups_;
  // A linear material's K (and D) never change, so A depends on c alone: a
  // setup at the c already factored has nothing to do. SUNDIALS asks for
  // such setups (ARKODE every 20 steps at the same gamma with fixed steps or
  // at max_step; IDA after a convergence failure at the same cj).
  if (form_ != NewtonForm::mass && system_.is_linear() && factored_once_ && c == factored_) return;
  switch (form_) {
    case NewtonForm::ida:
      system_.effective_matrix(c * c, c, 1.0, K_, A_);  // c^2 M + c D + K
      system_.effective_matrix(c, 1.0, 0.0, K_, B_);    // c M + D, for the solves
      break;
    case NewtonForm::arkode:
      system_.effective_matrix(1.0, c, c * c, K_, A_);  // M + c D + c^2 K
      break;
    case NewtonForm::mass:
      // M is constant: ARKODE sets its mass solver up once per (re)start.
      if (factored_once_) return;
      A_ = system_.mass();
      break;
  }
  if (!analysed_) {
    solver_->analyze(A_, matrix_properties(system_.model(), form_ == NewtonForm::mass || system_.symmetric_tangent()));
    analysed_ = true;
  }
  solver_->factor(A_);
  factored_ = c;
  factored_once_ = true;
}

void CondensedNewton::solve(const double* b, double* x) {
  const int n = n_;
  b1_ = Eigen::Map<const Eigen::VectorXd>(b, n);
  b2_ = Eigen::Map<const Eigen::VectorXd>(b + n, n);
  Eigen::Map<Eigen::VectorXd> x1(x, n), x2(x + n, n);
  const double c = factored_;
  switch (form_) {
    case NewtonForm::ida:
      // Row 1: c x1 - x2 = b1, so x2 = c x1 - b1; row 2 then gives
      // (c^2 M + c D + K) x1 = b2 + (c M + D) b1.
      B_.multiply_transposed(b1_, work_);  // B is symmetric: the gather product
      work_ += b2_;
      solver_->solve(work_);
      x1 = work_;
      x2 = c * work_ - b1_;
      break;
    case NewtonForm::arkode:
      // Row 1: x1 - c x2 = b1, so x1 = b1 + c x2; row 2 then gives
      // (M + c D + c^2 K) x2 = b2 - c K b1.
      if (system_.symmetric_tangent())
        K_.multiply_transposed(b1_, work_);
      else
        K_.multiply(b1_, work_);
      work_ = b2_ - c * work_;
      solver_->solve(work_);
      x2 = work_;
      x1 = b1_ + c * work_;
      break;
    case NewtonForm::mass:
      solver_->solve(b2_);
      x1 = b1_;
      x2 = b2_;
      break;
  }
}

void CondensedNewton::multiply(const double* x, double* y) {
  const int n = n_;
  x1_ = Eigen::Map<const Eigen::VectorXd>(x, n);
  x2_ = Eigen::Map<const Eigen::VectorXd>(x + n, n);
  Eigen::Map<Eigen::VectorXd> y1(y, n), y2(y + n, n);
  const double c = pending_;
  CscMatrix B;
  switch (form_) {
    case NewtonForm::ida:  // [[c I, -I], [K, c M + D]]
      system_.effective_matrix(c, 1.0, 0.0, K_, B);
      B.multiply(x2_, work_);
      K_.multiply_add(1.0, x1_, work_);
      y1 = c * x1_ - x2_;
      y2 = work_;
      break;
    case NewtonForm::arkode:  // [[I, -c I], [c K, M + c D]]
      system_.effective_matrix(1.0, c, 0.0, K_, B);
      B.multiply(x2_, work_);
      K_.multiply_add(c, x1_, work_);
      y1 = x1_ - c * x2_;
      y2 = work_;
      break;
    case NewtonForm::mass:  // [[I, 0], [0, M]]
      system_.mass().multiply_transposed(x2_, work_);  // M is symmetric: the gather product
      y1 = x1_;
      y2 = work_;
      break;
  }
}

}  // namespace bbfem::sundials
