// The one Newton solver of the fixed-step schemes and the static solve:
// g(x) = 0 with a Newton matrix the problem sets up and solves, a
// backtracking line search that never accepts an increase of its merit
// function, and three convergence tests (relative, absolute, small update).
//
// The problem owns its linear algebra (typically the effective matrix
// through a LinearSolver), so the same loop serves implicit Euler
// (x = v+), a static equilibrium (x = u) or any later fixed-step scheme.
//
// Convergence, checked at x0 (absolute test only) and after every iteration:
//   relative  ||g|| <= tol ||g(x0)||;
//   absolute  ||g|| <= atol scale, scale = NewtonProblem::residual_scale(x),
//             the size of the terms g sums (forces, momentum change): below
//             it g is round-off, which no iteration can remove (a stiff body
//             near equilibrium, a large step), so it counts as converged;
//   update    the Newton update is ||dx|| <= step_tol ||x|| (the SNES stol
//             test of PETSc): x no longer moves, the update is taken without
//             a line search (whose test would only see round-off) and the
//             solve ends;
//   stall     ||g|| <= stall_factor max(tol ||g(x0)||, atol scale) and ||g||
//             has not halved in 3 iterations, or the line search finds no
//             decrease there: the residual sits on a round-off floor.
// A problem without a scale (the default 0) has no absolute test.
//
// Lagged Newton matrix (NewtonOptions::lag_ratio = theta > 0), a modified
// Newton method: the matrix of an earlier setup is kept while it makes the
// residual fall fast, and set up afresh at the accepted x when an iteration
// reduced ||g|| by less, ||g_{k+1}|| > theta ||g_k||, or at a rate that
// would not reach the threshold in the iterations left, or when the problem
// says its matrix must not lag there (NewtonProblem::may_lag). The residual (and with
// it every rotation of a corotational force) is evaluated at every
// iteration as before: only the matrix lags. At x0 the problem may offer a
// matrix it kept from an earlier solve (NewtonProblem::reuse_setup: the
// previous step's, for the same step size); when the line search finds no
// decrease, the update is not finite, or (with a potential) it does not
// descend, with a lagged matrix, the iteration is repeated with a matrix set
// up at x before anything fails; the update test applies to updates of a
// fresh matrix only (a lagged one converges linearly, so a small update
// does not mean a small error).
// With a lagged matrix the iteration converges linearly, at a rate of
// about ||I - J_lag^{-1} J||, so theta bounds the rate it accepts (Kelley,
// Solving Nonlinear Equations with Newton's Method, SIAM 2003, sec. 2.3 and
// 1.3: the chord and Shamanskii methods; the convergence test of the lag
// after Brown, Hindmarsh and Petzold 1994, SIAM J. Sci. Comput. 15:1467,
// as IDA's and ARKODE's Newton iterations use it).
#pragma once

#include <Eigen/Core>

#include <vector>

namespace bbfem {

struct NewtonOptions {
  double tol = 1e-8;  // > 0: relative test ||g|| <= tol ||g(x0)||
  /// >= 0: absolute test ||g|| <= atol residual_scale(x). The default, about
  /// 4.5 machine epsilons, sits 30-100 times above the floors measured on
  /// implicit Euler steps (1e-17 to 3e-17 of the scale; README, "Newton and
  /// step cutting"); the stall test covers floors up to 100 times higher.
  double atol = 1e-15;
  /// >= 0: update test ||dx|| <= step_tol ||x|| (0: off).
  double step_tol = 1e-8;
  /// The stall test's band above the relative and absolute thresholds. A
  /// stiff body's element forces cancel to far smaller nodal forces, so
  /// ||g|| can stall at a few times the threshold with x exact to that
  /// floor, while genuine Newton convergence, quadratic or linear, never
  /// stalls.
  double stall_factor = 100;
  int max_iterations = 20;  // >= 1
  /// Halvings of the update the line search may try before the iteration
  /// fails (SolverError), >= 0.
  int max_halvings = 6;
  /// Take exactly one full update and stop (no residual at the result, no
  /// line search): the linearized one-solve schemes.
  bool single_iteration = false;
  /// In [0, 1): 0 sets the matrix up at every iteration; theta > 0 lags it
  /// (see the file comment) and sets it up afresh after an iteration with
  /// ||g_{k+1}|| > theta ||g_k||.
  double lag_ratio = 0;
};

/// The lag_ratio the fixed-step schemes use by default (`newton_matrix:
/// "lagged"`), measured on corotational P2 runs (README, "Lagged Newton
/// matrices"): of the ratios tried, the one with the least wall time.
constexpr double kNewtonLagRatio = 0.5;

/// Which test ended a converged Newton solve.
enum class NewtonTest { relative, absolute, update, stall, single_iteration };

struct NewtonResult {
  int iterations = 0;
  int line_search_halvings = 0;  // over all iterations
  NewtonTest converged_by = NewtonTest::relative;
  bool stalled = false;          // converged_by == stall
  int setups = 0;                // Newton matrices set up (x0's included); reused ones not
  /// ||g|| at x0 and after every iteration (only x0's for single_iteration).
  std::vector<double> residuals;
};

class NewtonProblem {
 public:
  virtual ~NewtonProblem() = default;
  /// g(x) into g. May throw StateError where g cannot be evaluated (the
  /// line search then tries a shorter update).
  virtual void residual(const Eigen::VectorXd& x, Eigen::VectorXd& g) = 0;
  /// Sets up the Newton matrix at x (a problem may keep an older one, e.g.
  /// a linear problem's). When g is not null, also writes g(x) there, so a
  /// problem that evaluates both in one pass pays for one.
  virtual void setup(const Eigen::VectorXd& x, Eigen::VectorXd* g) = 0;
  /// With a lagged matrix (NewtonOptions::lag_ratio > 0), at x0: when the
  /// problem holds a matrix of an earlier setup that solve() may still use
  /// (e.g. the previous step's, for the same step size), writes g(x) into g
  /// and returns true; otherwise returns false and does nothing (Newton
  /// then calls setup). The default: false.
  virtual bool reuse_setup(const Eigen::VectorXd& /*x*/, Eigen::VectorXd& /*g*/) { return false; }
  /// With a lagged matrix, after an accepted iteration: whether the matrix
  /// may be kept at the new x at all (false: set up afresh, e.g. where
  /// elements are inverted or nearly so and the tangent changes abruptly).
  /// The default: true.
  virtual bool may_lag() { return true; }
  /// Overwrites rhs with J^{-1} rhs for the matrix of the last setup.
  virtual void solve(Eigen::VectorXd& rhs) = 0;
  /// A potential whose gradient is g, when the problem has one (the static
  /// energy E(u) - f_ext.u; implicit Euler's incremental potential), for
  /// the line search: returns false when there is none.
  virtual bool merit(const Eigen::VectorXd& /*x*/, double& value) {
    value = 0;
    return false;
  }
  /// The size of the terms that g(x) sums, in the units and norm of g, for
  /// the absolute test: g carries a round-off of about eps times this
  /// (e.g. implicit Euler: ||M w|| + ||M v|| + h (the internal force's
  /// scale + ||f_ext|| + ||D w||)). Called once per iteration, at the
  /// accepted x. 0 (the default): no absolute test.
  virtual double residual_scale(const Eigen::VectorXd& /*x*/) { return 0; }
};

/// Newton from x (updated in place): setup at x0, then per iteration a
/// solve, the update test, the line search, the other tests at the accepted
/// point and a setup there (see the file comment).
///
/// Line search: the update x + alpha dx (alpha = 1, 1/2, ..., 2^-max_halvings)
/// is accepted when it decreases the merit function:
/// - with a potential Pi (NewtonProblem::merit) along which dx descends
///   (g.dx < 0): Armijo's rule Pi(x + alpha dx) <= Pi(x) + 1e-4 alpha g.dx;
///   or, where the change of Pi is within its round-off (1e-10 |Pi|, the
///   relative accuracy of a sum of element energies that cancel positions;
///   near the solution every change of Pi is), a decrease of the residual
///   norm ||g(x + alpha dx)|| < (1 - 1e-4 alpha) ||g(x)||;
/// - otherwise (no potential, or an indefinite Newton matrix whose dx
///   climbs it): that decrease of the residual norm.
/// A trial whose residual is not finite or throws StateError is rejected.
/// When no trial is accepted, the iteration fails (SolverError), unless
/// ||g|| is already in the stall band (then x is returned, stalled): the
/// last trial is never taken regardless. The potential matters for stiff
/// problems: a bending step stretches the stiff axial fibres to second
/// order, so ||g|| grows on a full Newton step that the energy (and the
/// next iteration) accept.
///
/// Throws SolverError when the residual at x0 or the update is not finite,
/// the line search fails, or no test is met in max_iterations (the message
/// names the residuals and the thresholds); StateError from the problem at
/// x0; InputError for invalid options.
NewtonResult solve_newton(NewtonProblem& problem, Eigen::VectorXd& x, const NewtonOptions& options);

}  // namespace bbfem
