// The seam through which every integrator and the static solve solve their
// Newton systems with the effective matrix A = alpha M + beta D + gamma K(u):
// analyse a pattern once, factor (or refactor, or set up a preconditioner
// for) values, solve. Direct and iterative solvers implement the same
// interface; this build ships KLU, CHOLMOD and preconditioned Krylov
// solvers (pcg_solver.cpp).
//
// Direct solves check themselves (lib/linalg/details/checked_solve.hpp):
// after a solve of A x = b (the first after each factorization and every
// 8th, see DirectSolveOptions::check_every) the normwise backward error
//   eta = ||b - A x||_inf / (||A||_inf ||x||_inf + ||b||_inf)
// (Rigal and Gaches 1967; Higham, Accuracy and Stability of Numerical
// Algorithms, 2nd ed., Thm 7.1: the smallest relative perturbation of A and
// b that x solves exactly) is computed with one product by the matrix the
// solver factored, and when it is above DirectSolveOptions::
// backward_error_bound, x is refined, x += A^{-1} (b - A x), while eta
// keeps falling. Each factorization that sets a new low of the cheap pivot
// ratio (the first one included) also gets a 1-norm condition estimate
// kappa_1(A) = ||A||_1 ||A^{-1}||_1 (Hager 1984, Higham 1988). The forward
// error of x is then bounded by about kappa_1 * max(eta, eps)
// (forward_error_bound).
#pragma once

#include <bbfem/linalg/sparse_matrix.hpp>

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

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
  /// The displacement component (0, 1, 2) of every free DOF, or empty when
  /// every node keeps all three (free DOFs then interleave x, y, z per
  /// node). For systems AMG, which needs to know which unknowns belong to
  /// one function (lib/linalg/details/hypre_amg.cpp).
  std::vector<int> dof_component;
};

struct LinearSolverStats {
  int analyses = 0;
  int factorizations = 0;    // fresh numeric factorizations (or preconditioner setups)
  int refactorizations = 0;  // numeric refactorizations reusing the pivot order
  int solves = 0;
  long iterations = 0;       // total iterations of an iterative solver (0 for direct ones)
  int last_iterations = 0;   // of the latest solve
  std::string preconditioner;  // an iterative solver's: "amg", "ic" or "jacobi"
  long factor_nonzeros = 0;  // L + U (+ off-diagonal blocks) of the last factorization
  /// Cheap reciprocal condition estimate of the last factorization: KLU's
  /// min |u_ii| / max |u_ii|, CHOLMOD's (min l_ii / max l_ii)^2. Often
  /// orders of magnitude above 1 / condition_estimate.
  double rcond = 0;
  long fallbacks = 0;  // factorizations an LU did because Cholesky failed
  double seconds_analysis = 0, seconds_factorization = 0, seconds_solve = 0;

  // Accuracy of a direct solver's solves (see the file comment).
  long checked_solves = 0;        // solves whose backward error was computed
  long refined_solves = 0;        // of them, those above the bound before refinement
  long refinements = 0;           // refinement steps over all solves
  double max_backward_error = 0;  // largest eta of a checked solve, after refinement
  /// Largest 1-norm condition estimate kappa_1(A) over the factorizations
  /// that had one (0: none yet), and how many had one.
  double condition_estimate = 0;
  int condition_estimates = 0;
  double seconds_checks = 0;  // residual products, refinements and condition estimates
};

/// The bound on the relative forward error ||x - x_exact|| / ||x|| (1-norm
/// or inf-norm) that the stats imply, kappa_1 * max(eta_max, eps): the
/// normwise perturbation bound to first order (Higham, Accuracy and
/// Stability of Numerical Algorithms, ch. 7); 0 before any condition
/// estimate. Above 1 the
/// solutions may have no correct digit; -log10 of it is the number of
/// digits that are guaranteed.
double forward_error_bound(const LinearSolverStats& stats);

/// Settings of the self-check of a direct solver's solves.
struct DirectSolveOptions {
  /// Refine a solve whose normwise backward error is above this. A
  /// backward-stable factorization gives a few eps (2e-17 to 2e-16
  /// measured on P2 stiffness and effective matrices with KLU and CHOLMOD);
  /// 1e-14 (about 45 eps) flags pivot growth (a refactorization on a stale
  /// pivot order, a nearly indefinite Cholesky) that costs digits.
  double backward_error_bound = 1e-14;
  /// At most this many refinement steps per solve (0: check, never refine);
  /// refinement also stops when eta has not halved (as LAPACK's dgerfs).
  int max_refinements = 5;
  /// Check the first solve after each factorization and then every
  /// check_every-th one; once a check finds eta above the bound, every
  /// solve until the next factorization. The backward error of a solve is
  /// bounded through the factor's growth, the same for every right-hand
  /// side, so the first solve of a factor samples it; checking every solve
  /// cost 7-15 % of a CHOLMOD IDA run (README, "Accuracy of the linear
  /// solves"). 1: every solve.
  int check_every = 8;
  /// false: no check, no refinement, no copy of the matrix (the condition
  /// estimate stays).
  bool check_solves = true;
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

/// KLU (SuiteSparse): BTF + fill-reducing ordering + left-looking LU; its
/// condition estimate is klu_condest.
std::unique_ptr<LinearSolver> make_klu_solver(KluOrdering ordering = KluOrdering::amd,
                                              const DirectSolveOptions& options = {});

/// CHOLMOD (SuiteSparse): supernodal LL^T on CHOLMOD's default ordering
/// (AMD, or METIS/NESDIS when it fills less), for symmetric matrices. Falls
/// back to KLU (on the same pattern) for every factorization when analysed
/// with properties.symmetric == false, and for one factorization (counted
/// in stats().fallbacks) when CHOLMOD finds the matrix not positive
/// definite; the next factor() tries Cholesky again. The condition
/// estimate is Hager's 1-norm estimator on the Cholesky solves.
std::unique_ptr<LinearSolver> make_cholmod_solver(const DirectSolveOptions& options = {});

/// The preconditioner of make_pcg_solver: BoomerAMG (hypre's algebraic
/// multigrid, one V-cycle per application; only when bbfem is built with
/// BBFEM_WITH_HYPRE), an incomplete Cholesky factor (Eigen's
/// IncompleteCholesky: threshold IC with a diagonal shift retried on
/// breakdown, on an AMD ordering), or the inverse diagonal (Jacobi).
enum class Preconditioner { amg, incomplete_cholesky, jacobi };

/// The name a scene file and stats.json use: "amg", "ic", "jacobi".
const char* preconditioner_key(Preconditioner p);

/// True when this build has hypre's BoomerAMG (CMake option BBFEM_WITH_HYPRE).
bool amg_available();

/// Settings of the iterative solver.
struct IterativeSolveOptions {
  /// amg where available (the best measured on P2 elasticity, README
  /// "Iterative solvers"), else incomplete_cholesky.
  Preconditioner preconditioner = amg_available() ? Preconditioner::amg : Preconditioner::incomplete_cholesky;
  /// Relative residual ||b - A x||_2 <= rtol ||b||_2 of solve(b), which
  /// starts from x = 0 (solve(b, x, tolerance) takes its own). > 0.
  double rtol = 1e-10;
  int max_iterations = 1000;  // per solve, >= 1
  /// The preconditioner built on an older matrix is kept while a solve
  /// needs at most rebuild_growth times the iterations of the first solve
  /// after its setup (and at most rebuild_iterations, when > 0); past that,
  /// the next factor() builds it anew. >= 1.
  double rebuild_growth = 2.0;
  int rebuild_iterations = 0;
  /// Krylov vectors kept between restarts of GMRES (unsymmetric matrices).
  int gmres_restart = 50;
};

/// Preconditioned Krylov solver. factor(A) copies A's values (the
/// operator) and sets up the preconditioner only when there is none, when
/// the previous solve asked for a rebuild (its iterations grew past the
/// thresholds above) or when a solve failed on a preconditioner of an
/// older matrix; stats().factorizations counts those setups. Solves:
/// - analysed symmetric: conjugate gradients; when CG meets p.Ap <= 0 the
///   matrix is indefinite and the solve restarts with MINRES (same
///   preconditioner, which must be positive definite), as do the further
///   solves on the same factor(); counted in stats().fallbacks;
/// - analysed unsymmetric (or a preconditioner MINRES finds indefinite):
///   restarted GMRES, right-preconditioned.
/// A solve that does not reach its tolerance in max_iterations even after
/// a fresh preconditioner throws SolverError. Throws InputError for
/// invalid options or amg in a build without hypre.
std::unique_ptr<LinearSolver> make_pcg_solver(const IterativeSolveOptions& options = {});

}  // namespace bbfem
