// CHOLMOD (SuiteSparse; Chen, Davis, Hager, Rajamanickam, ACM TOMS 35(3),
// 2008): supernodal LL^T of the symmetric effective matrix. Why beside KLU:
// on P2 elasticity patterns the supernodes turn the factorization into
// dense BLAS-3 blocks, 5-20x faster than KLU's left-looking LU per
// factorization (DESIGN.md "Linear solvers are pluggable"), and the factor
// is half the size.
//
// The pattern is analysed once with CHOLMOD's default strategy (AMD, and
// METIS / NESDIS when AMD's fill is poor); every factor() is a numeric
// factorization on that symbolic factor (no pivoting, so there is no
// "refactorization" to distinguish: stats().refactorizations stays 0).
// CHOLMOD reads the upper triangle of the full CSC matrix (stype = 1).
// Solves go through cholmod_solve2 with its workspace (X, Y, E) kept between
// calls: no allocation per solve after the first.
//
// The price: Cholesky needs a symmetric positive definite matrix, and the
// effective matrix A = alpha M + beta D + gamma K(u) is indefinite when K(u)
// is (large steps, compression, buckling, inverted elements, static solves
// near a limit point). Fallbacks, both to a KLU analysed on the same pattern
// (made lazily, owned here):
// - analyze() with properties.symmetric == false (the paper corotation's
//   tangent): every factor and solve goes to KLU;
// - a factorization that CHOLMOD reports CHOLMOD_NOT_POSDEF: that one
//   factorization and its solves go to KLU, counted in stats().fallbacks
//   (and in factorizations); the next factor() tries Cholesky again.
//
// BLAS threads: the supernodal factorization calls BLAS-3 (dsyrk, dgemm,
// dpotrf, dtrsm) on the supernodes; with Debian's OpenBLAS active (the
// README's setup and CI install it) OpenBLAS uses every core there, which
// is right: the element loops do not run meanwhile. The solves are
// BLAS-2 (dtrsv, dgemv per supernode), bound by reading L once forwards and
// once backwards: threads only add synchronisation, and measured on the
// 960-tet cantilever (2 cores, another build running) a solve took 4.7 ms
// with 2 OpenBLAS threads against 1.1 ms with 1. So each solve runs with
// OpenBLAS capped at one thread (found at run time with dlsym; nothing to do
// with the reference BLAS) and the previous count restored after it.
// The element loops run on OpenMP threads (lib/util/parallel.hpp) in other
// phases than the factorization. The pthreads build of OpenBLAS (the
// README's setup) keeps its own pool but takes its thread count from
// OMP_NUM_THREADS when OPENBLAS_NUM_THREADS is unset, so one variable sets
// both, and the pools do not work at the same time. The OpenMP build
// (libopenblas0-openmp) shares libgomp's pool, but measured on this shared
// machine it made a 4,200-tet factorization 10-15x slower (README,
// "Parallel element loops"). Its openblas_set_num_threads also sets
// OpenMP's count, so SerialBlas caps both and restores OpenMP's count
// last: a caller's set_max_threads survives a solve with either build.
//
// Tested in tests/test_linear_solver.cpp against KLU and a dense solve, on
// refactorization with new values, on the indefinite fallback and its
// return to Cholesky, and on the unsymmetric route.
#include <bbfem/linalg/details/checked_solve.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/util/error.hpp>
#include <bbfem/util/parallel.hpp>
#include <bbfem/util/timer.hpp>

#include <cholmod.h>
#include <dlfcn.h>

#include <algorithm>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace bbfem {
namespace {

/// OpenBLAS capped at one thread while it lives, when OpenBLAS is the BLAS
/// in use, and OpenMP's thread count too (which the OpenMP build of
/// OpenBLAS follows); both restored after.
class SerialBlas {
 public:
  SerialBlas() : omp_threads_(max_threads()) {
    if (set_ && get_ && (threads_ = get_()) > 1) set_(1);
    if (omp_threads_ > 1) set_max_threads(1);
  }
  ~SerialBlas() {
    if (threads_ > 1) set_(threads_);
    set_max_threads(omp_threads_);  // after set_, which may have changed it
  }
  SerialBlas(const SerialBlas&) = delete;
  SerialBlas& operator=(const SerialBlas&) = delete;

 private:
  using Set = void (*)(int);
  using Get = int (*)();
  static inline const Set set_ = reinterpret_cast<Set>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  static inline const Get get_ = reinterpret_cast<Get>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  int threads_ = 0;
  int omp_threads_ = 1;
};

class CholmodSolver final : public LinearSolver {
 public:
  explicit CholmodSolver(const DirectSolveOptions& options) : options_(options), check_(options) {
    cholmod_start(&common_);
    common_.supernodal = CHOLMOD_SUPERNODAL;
    // An indefinite matrix is detected at the first bad supernode and the
    // rest is not factored: the LU redoes it anyway.
    common_.quick_return_if_not_posdef = 1;
    // Failures are reported through exceptions, not printed.
    common_.print = 0;
    common_.error_handler = nullptr;
  }
  ~CholmodSolver() override {
    release();
    cholmod_finish(&common_);
  }
  CholmodSolver(const CholmodSolver&) = delete;
  CholmodSolver& operator=(const CholmodSolver&) = delete;

  using LinearSolver::analyze;
  void analyze(const CscMatrix& A, const MatrixProperties& properties) override {
    Timer t;
    release();
    n_ = A.n;
    symmetric_ = properties.symmetric;
    lu_analysed_ = false;
    on_lu_ = false;
    factored_ = false;
    if (symmetric_) {
      cholmod_sparse view = wrap(A);
      factor_ = cholmod_analyze(&view, &common_);
      if (!factor_) fail("cholmod_analyze");
      lnz_ = static_cast<long>(common_.lnz);
      check_.analyze(A, details::CheckedSolve::Storage::upper);
    } else {
      analyze_lu(A);
    }
    ++stats_.analyses;
    stats_.seconds_analysis += t.seconds();
  }

  void factor(const CscMatrix& A) override {
    if (A.n != n_ || (symmetric_ && !factor_) || (!symmetric_ && !lu_analysed_))
      throw std::logic_error("CHOLMOD: factor before analyze");
    if (!symmetric_) {
      lu_factor(A);
      return;
    }
    Timer t;
    cholmod_sparse view = wrap(A);
    factored_ = false;
    const int ok = cholmod_factorize(&view, factor_, &common_);
    if (!ok || common_.status < CHOLMOD_OK) fail("cholmod_factorize");
    if (common_.status == CHOLMOD_NOT_POSDEF) {
      stats_.seconds_factorization += t.seconds();
      ++stats_.fallbacks;
      lu_factor(A);
      return;
    }
    on_lu_ = false;
    factored_ = true;
    ++stats_.factorizations;
    stats_.factor_nonzeros = lnz_;
    stats_.rcond = cholmod_rcond(factor_, &common_);
    if (check_.factored(A, stats_.rcond)) {
      const Timer estimate;
      const SerialBlas serial;
      auto solve = [&](Eigen::VectorXd& x) { solve_factored(x); };  // A^{-T} = A^{-1}
      check_.record_condition(check_.one_norm() * details::estimate_inverse_one_norm(n_, solve, solve), stats_);
      stats_.seconds_checks += estimate.seconds();
    }
    stats_.seconds_factorization += t.seconds();
  }

  using LinearSolver::solve;
  void solve(Eigen::VectorXd& b) override {
    if (on_lu_) {
      delegate([&] { lu_->solve(b); });
      return;
    }
    if (!factor_ || !factored_) throw std::logic_error("CHOLMOD: solve before factor");
    Timer t;
    const SerialBlas serial;
    check_.solve(b, [&](Eigen::VectorXd& x) { solve_factored(x); }, stats_);
    ++stats_.solves;
    stats_.seconds_solve += t.seconds();
  }

  std::unique_ptr<LinearSolver> another() const override { return make_cholmod_solver(options_); }
  const LinearSolverStats& stats() const override { return stats_; }
  std::string name() const override {
    return symmetric_ || !lu_ ? "cholmod (supernodal)" : "cholmod -> " + lu_->name() + " (matrix not symmetric)";
  }

 private:
  /// x = A^{-1} x by the Cholesky factor.
  void solve_factored(Eigen::VectorXd& x) {
    cholmod_dense B{};
    B.nrow = static_cast<size_t>(x.size());
    B.ncol = 1;
    B.nzmax = B.nrow;
    B.d = B.nrow;
    B.x = x.data();
    B.xtype = CHOLMOD_REAL;
    B.dtype = CHOLMOD_DOUBLE;
    if (!cholmod_solve2(CHOLMOD_A, factor_, &B, nullptr, &X_, nullptr, &Y_, &E_, &common_)) fail("cholmod_solve2");
    std::memcpy(x.data(), X_->x, sizeof(double) * static_cast<size_t>(x.size()));
  }

  static cholmod_sparse wrap(const CscMatrix& A) {
    cholmod_sparse s{};
    s.nrow = s.ncol = static_cast<size_t>(A.n);
    s.nzmax = static_cast<size_t>(A.nonzeros());
    s.p = const_cast<int*>(A.col_start.data());
    s.i = const_cast<int*>(A.row_index.data());
    s.x = const_cast<double*>(A.values.data());
    s.stype = 1;  // symmetric, upper triangle stored (the lower one is ignored)
    s.itype = CHOLMOD_INT;
    s.xtype = CHOLMOD_REAL;
    s.dtype = CHOLMOD_DOUBLE;
    s.sorted = 1;
    s.packed = 1;
    return s;
  }

  void analyze_lu(const CscMatrix& A) {
    if (!lu_) lu_ = make_klu_solver(KluOrdering::amd, options_);
    lu_->analyze(A);
    lu_analysed_ = true;
  }

  /// The LU factorization of A, its counters and times added to this
  /// solver's; the next solves use it.
  void lu_factor(const CscMatrix& A) {
    if (!lu_analysed_) {
      Timer t;
      analyze_lu(A);
      stats_.seconds_analysis += t.seconds();
    }
    on_lu_ = false;  // a singular LU (SolverError) leaves no usable factor
    delegate([&] { lu_->factor(A); });
    on_lu_ = true;
    stats_.factor_nonzeros = lu_->stats().factor_nonzeros;
    stats_.rcond = lu_->stats().rcond;
  }

  /// Runs f on the LU and adds what it did to stats_.
  template <class F>
  void delegate(F&& f) {
    const LinearSolverStats before = lu_->stats();
    try {
      f();
    } catch (...) {
      add_difference(before, lu_->stats());
      throw;
    }
    add_difference(before, lu_->stats());
  }

  void add_difference(const LinearSolverStats& before, const LinearSolverStats& after) {
    stats_.factorizations += after.factorizations - before.factorizations;
    stats_.refactorizations += after.refactorizations - before.refactorizations;
    stats_.solves += after.solves - before.solves;
    stats_.seconds_factorization += after.seconds_factorization - before.seconds_factorization;
    stats_.seconds_solve += after.seconds_solve - before.seconds_solve;
    stats_.checked_solves += after.checked_solves - before.checked_solves;
    stats_.refined_solves += after.refined_solves - before.refined_solves;
    stats_.refinements += after.refinements - before.refinements;
    stats_.condition_estimates += after.condition_estimates - before.condition_estimates;
    stats_.seconds_checks += after.seconds_checks - before.seconds_checks;
    // The LU's worst cases are this solver's too.
    stats_.max_backward_error = std::max(stats_.max_backward_error, after.max_backward_error);
    stats_.condition_estimate = std::max(stats_.condition_estimate, after.condition_estimate);
  }

  void release() {
    if (factor_) cholmod_free_factor(&factor_, &common_);
    if (X_) cholmod_free_dense(&X_, &common_);
    if (Y_) cholmod_free_dense(&Y_, &common_);
    if (E_) cholmod_free_dense(&E_, &common_);
  }

  [[noreturn]] void fail(const char* what) const {
    std::ostringstream s;
    s << "CHOLMOD: " << what << " failed (status " << common_.status << ")";
    throw SolverError(s.str());
  }

  DirectSolveOptions options_;
  details::CheckedSolve check_;
  cholmod_common common_{};
  cholmod_factor* factor_ = nullptr;
  cholmod_dense *X_ = nullptr, *Y_ = nullptr, *E_ = nullptr;  // cholmod_solve2's reusable workspace
  int n_ = 0;
  long lnz_ = 0;
  bool symmetric_ = false;
  bool factored_ = false;             // factor_ holds a complete Cholesky factor
  std::unique_ptr<LinearSolver> lu_;  // the fallback, made at first need
  bool lu_analysed_ = false;          // on the current pattern
  bool on_lu_ = false;                // the current factorization is lu_'s
  LinearSolverStats stats_;
};

}  // namespace

std::unique_ptr<LinearSolver> make_cholmod_solver(const DirectSolveOptions& options) {
  return std::make_unique<CholmodSolver>(options);
}

}  // namespace bbfem
