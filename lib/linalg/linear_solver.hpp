// The seam through which every integrator and the static solve solve their
// Newton systems with the effective matrix A = alpha M + beta D + gamma K(u):
// analyse a pattern once, factor (or refactor, or set up a preconditioner
// for) values, solve. Direct and iterative solvers implement the same
// interface; this build ships KLU and CHOLMOD.
#pragma once

#include <bbfem/linalg/sparse_matrix.hpp>

#include <Eigen/Core>

#include <memory>
#include <string>

namespace bbfem {

/// What the caller knows of the matrices it will factor, given once with
/// the pattern.
struct MatrixProperties {
  /// The values will be symmetric (the consistent corotational and the
  /// linear tangents; not the paper force's): a solver may use Cholesky.
  bool symmetric = false;
  /// Columns spanning the near-null space of the stiffness (the six rigid
  /// modes over the free DOFs, for algebraic multigrid), or empty. Direct
  /// solvers ignore it.
  Eigen::MatrixXd near_null_space;
};

struct LinearSolverStats {
  int analyses = 0;
  int factorizations = 0;    // fresh numeric factorizations (or preconditioner setups)
  int refactorizations = 0;  // numeric refactorizations reusing the pivot order
  int solves = 0;
  long iterations = 0;       // total iterations of an iterative solver (0 for direct ones)
  int last_iterations = 0;   // of the latest solve
  long factor_nonzeros = 0;  // L + U (+ off-diagonal blocks) of the last factorization
  double rcond = 0;          // reciprocal condition estimate of the last factorization
  long fallbacks = 0;  // factorizations an LU did because Cholesky failed
  double seconds_analysis = 0, seconds_factorization = 0, seconds_solve = 0;
};

class LinearSolver {
 public:
  virtual ~LinearSolver() = default;
  /// Symbolic analysis of the pattern of A (values ignored). Must precede
  /// factor; a new call forgets the previous pattern.
  virtual void analyze(const CscMatrix& A, const MatrixProperties& properties) = 0;
  void analyze(const CscMatrix& A) { analyze(A, MatrixProperties{}); }
  /// Numeric factorization of A, whose pattern is the analysed one. After
  /// the first call, implementations may refactor with the previous pivot
  /// order and fall back to a fresh factorization when that is unstable.
  /// Throws SolverError when A is singular.
  virtual void factor(const CscMatrix& A) = 0;
  /// Solves A x = b in place (to round-off for a direct solver, to the
  /// tolerance of solve(b, x, tolerance) with x = 0 for an iterative one).
  virtual void solve(Eigen::VectorXd& b) = 0;
  /// Solves A x = b with x's entries as the initial guess, to a relative
  /// residual of `tolerance` (ignored by direct solvers, which solve to
  /// round-off).
  virtual void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x, double tolerance) {
    (void)tolerance;
    x = b;
    solve(x);
  }
  virtual bool is_iterative() const { return false; }
  /// A new solver of the same kind and settings, with no pattern, factor or
  /// counters: for another matrix of the same run (the mass matrix).
  virtual std::unique_ptr<LinearSolver> another() const = 0;
  virtual const LinearSolverStats& stats() const = 0;
  virtual std::string name() const = 0;
};

enum class KluOrdering { amd, colamd };

/// KLU (SuiteSparse): BTF + fill-reducing ordering + left-looking LU.
std::unique_ptr<LinearSolver> make_klu_solver(KluOrdering ordering = KluOrdering::amd);

/// CHOLMOD (SuiteSparse): supernodal LL^T on CHOLMOD's default ordering
/// (AMD, or METIS/NESDIS when it fills less), for symmetric matrices. Falls
/// back to KLU (on the same pattern) for every factorization when analysed
/// with properties.symmetric == false, and for one factorization (counted
/// in stats().fallbacks) when CHOLMOD finds the matrix not positive
/// definite; the next factor() tries Cholesky again.
std::unique_ptr<LinearSolver> make_cholmod_solver();

}  // namespace bbfem
