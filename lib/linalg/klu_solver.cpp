// KLU (SuiteSparse; Davis and Palamadai Natarajan, ACM TOMS 37(3), 2010):
// BTF, a fill-reducing ordering (AMD by default: 40 % fewer factor
// nonzeros than COLAMD on P2 patterns, README "Performance") and a
// left-looking LU with partial pivoting. factor() refactors on the previous
// pivot order while KLU's pivot ratio stays above 1e-12, which saves the
// pivot search; a pivot order gone stale can still grow the factor, which
// the solves' self-check (details/checked_solve.hpp) finds and refines.
// The condition estimate is klu_condest (Hager's 1-norm estimator), made
// when the self-check asks for one.
//
// Tested in tests/test_linear_solver.cpp against dense solves and CHOLMOD,
// and on refinement after a stale pivot order.
#include <bbfem/linalg/details/checked_solve.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/util/error.hpp>
#include <bbfem/util/timer.hpp>

#include <klu.h>

#include <sstream>
#include <stdexcept>

namespace bbfem {
namespace {

/// When klu_refactor's pivots have degraded this far (KLU's cheap rcond
/// estimate: min |u_ii| / max |u_ii|) the pivot order is refreshed with a new
/// factorization.
constexpr double kRefactorRcondLimit = 1e-12;

class KluSolver final : public LinearSolver {
 public:
  KluSolver(KluOrdering ordering, const DirectSolveOptions& options) : options_(options), check_(options) {
    klu_defaults(&common_);
    common_.ordering = ordering == KluOrdering::amd ? 0 : 1;
  }
  ~KluSolver() override { release(); }
  KluSolver(const KluSolver&) = delete;
  KluSolver& operator=(const KluSolver&) = delete;

  using LinearSolver::analyze;
  void analyze(const CscMatrix& A, const MatrixProperties& /*properties: LU needs none*/) override {
    Timer t;
    release();
    n_ = A.n;
    symbolic_ = klu_analyze(A.n, const_cast<int*>(A.col_start.data()),
                            const_cast<int*>(A.row_index.data()), &common_);
    if (!symbolic_) fail("klu_analyze");
    check_.analyze(A, details::CheckedSolve::Storage::full);
    ++stats_.analyses;
    stats_.seconds_analysis += t.seconds();
  }

  void factor(const CscMatrix& A) override {
    if (!symbolic_ || A.n != n_) throw std::logic_error("KLU: factor before analyze");
    Timer t;
    int* Ap = const_cast<int*>(A.col_start.data());
    int* Ai = const_cast<int*>(A.row_index.data());
    double* Ax = const_cast<double*>(A.values.data());
    bool fresh = true;
    if (numeric_) {
      if (klu_refactor(Ap, Ai, Ax, symbolic_, numeric_, &common_) && klu_rcond(symbolic_, numeric_, &common_) &&
          common_.rcond > kRefactorRcondLimit) {
        fresh = false;
        ++stats_.refactorizations;
      } else {
        klu_free_numeric(&numeric_, &common_);
      }
    }
    if (fresh) {
      numeric_ = klu_factor(Ap, Ai, Ax, symbolic_, &common_);
      if (!numeric_) fail("klu_factor");
      klu_rcond(symbolic_, numeric_, &common_);
      ++stats_.factorizations;
      stats_.factor_nonzeros = numeric_->lnz + numeric_->unz + numeric_->nzoff;
    }
    stats_.rcond = common_.rcond;
    if (!(common_.rcond > 0)) {
      std::ostringstream s;
      s << "KLU: the matrix is singular (rcond " << common_.rcond
        << "): is the body free to move rigidly or are clamped regions empty?";
      throw SolverError(s.str());
    }
    if (check_.factored(A, common_.rcond)) {
      // klu_condest: ||A||_1 times Hager's estimate of ||A^{-1}||_1.
      const Timer estimate;
      if (!klu_condest(Ap, Ax, symbolic_, numeric_, &common_)) fail("klu_condest");
      check_.record_condition(common_.condest, stats_);
      stats_.seconds_checks += estimate.seconds();
    }
    stats_.seconds_factorization += t.seconds();
  }

  using LinearSolver::solve;
  void solve(Eigen::VectorXd& b) override {
    if (!numeric_) throw std::logic_error("KLU: solve before factor");
    Timer t;
    check_.solve(
        b,
        [&](Eigen::VectorXd& x) {
          if (!klu_solve(symbolic_, numeric_, n_, 1, x.data(), &common_)) fail("klu_solve");
        },
        stats_);
    ++stats_.solves;
    stats_.seconds_solve += t.seconds();
  }

  std::unique_ptr<LinearSolver> another() const override {
    return make_klu_solver(common_.ordering == 0 ? KluOrdering::amd : KluOrdering::colamd, options_);
  }
  const LinearSolverStats& stats() const override { return stats_; }
  std::string name() const override {
    return common_.ordering == 0 ? "klu (amd)" : "klu (colamd)";
  }

 private:
  void release() {
    if (numeric_) klu_free_numeric(&numeric_, &common_);
    if (symbolic_) klu_free_symbolic(&symbolic_, &common_);
  }
  [[noreturn]] void fail(const char* what) const {
    std::ostringstream s;
    s << "KLU: " << what << " failed (status " << common_.status << ")";
    throw SolverError(s.str());
  }

  DirectSolveOptions options_;
  details::CheckedSolve check_;
  klu_common common_{};
  klu_symbolic* symbolic_ = nullptr;
  klu_numeric* numeric_ = nullptr;
  int n_ = 0;
  LinearSolverStats stats_;
};

}  // namespace

std::unique_ptr<LinearSolver> make_klu_solver(KluOrdering ordering, const DirectSolveOptions& options) {
  return std::make_unique<KluSolver>(ordering, options);
}

}  // namespace bbfem
