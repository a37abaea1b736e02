// The one Newton solver of the fixed-step schemes and the static solve:
// g(x) = 0 with a Newton matrix the problem sets up and solves, a
// backtracking line search on ||g||, and a relative convergence test.
//
// The problem owns its linear algebra (typically the effective matrix
// through a LinearSolver), so the same loop serves implicit Euler
// (x = v+), a static equilibrium (x = u) or any later fixed-step scheme.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace bbfem {

struct NewtonOptions {
  double tol = 1e-8;        // converged when ||g|| <= tol ||g(x0)|| (or g = 0)
  /// Also converged when ||g|| <= stall_factor tol ||g(x0)|| and it has not
  /// halved in 3 iterations: the residual sits on its round-off floor. A
  /// stiff body's element forces cancel to far smaller nodal forces, so
  /// ||g|| / ||g(x0)|| can stall at a few times 1e-8 with x exact to that
  /// floor (a steel cantilever's first implicit-Euler step: 5e-8), while
  /// genuine Newton convergence, quadratic or linear, never stalls.
  double stall_factor = 100;
  int max_iterations = 20;  // >= 1
  /// Halvings of the update the line search may try; the last trial is
  /// taken whatever its residual, so a stalled line search still moves.
  int max_halvings = 6;
  /// Take exactly one full update and stop (no residual at the result):
  /// the linearized one-solve schemes.
  bool single_iteration = false;
};

struct NewtonResult {
  int iterations = 0;
  int line_search_halvings = 0;  // over all iterations
  bool stalled = false;          // converged by the stall rule (see NewtonOptions)
  /// ||g|| at x0 and after every iteration (only x0's for single_iteration).
  std::vector<double> residuals;
};

class NewtonProblem {
 public:
  virtual ~NewtonProblem() = default;
  /// g(x) into g.
  virtual void residual(const Eigen::VectorXd& x, Eigen::VectorXd& g) = 0;
  /// Sets up the Newton matrix at x (a problem may keep an older one, e.g.
  /// a linear problem's). When g is not null, also writes g(x) there, so a
  /// problem that evaluates both in one pass pays for one.
  virtual void setup(const Eigen::VectorXd& x, Eigen::VectorXd* g) = 0;
  /// Overwrites rhs with J^{-1} rhs for the matrix of the last setup.
  virtual void solve(Eigen::VectorXd& rhs) = 0;
  /// A potential whose gradient is g, when the problem has one (the static
  /// energy E(u) - f_ext.u; implicit Euler's incremental potential), for
  /// the line search: returns false when there is none.
  virtual bool merit(const Eigen::VectorXd& /*x*/, double& /*value*/) { return false; }
};

/// Newton from x (updated in place): setup at x0, then per iteration a
/// solve, the line search, and a setup at the accepted point.
///
/// Line search: the update x + alpha dx (alpha = 1, 1/2, ...) is accepted
/// when it decreases the potential by Armijo's rule, Pi(x + alpha dx) <=
/// Pi(x) + 1e-4 alpha g.dx (only where dx is a descent direction), or the
/// residual norm, ||g(x + alpha dx)|| < (1 - 1e-4 alpha) ||g(x)||. The
/// potential matters for stiff problems: a bending step stretches the
/// stiff axial fibres to second order, so ||g|| grows on a full Newton
/// step that the energy (and the next iteration) accept. Throws
/// SolverError when the residual stops being finite or the tolerance is not
/// reached in max_iterations (the message names the residuals), StateError
/// when x does.
NewtonResult solve_newton(NewtonProblem& problem, Eigen::VectorXd& x, const NewtonOptions& options);

}  // namespace bbfem
