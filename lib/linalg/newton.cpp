#include <bbfem/linalg/newton.hpp>

#include <bbfem/util/error.hpp>

#include <cmath>
#include <sstream>

namespace bbfem {

NewtonResult solve_newton(NewtonProblem& problem, Eigen::VectorXd& x, const NewtonOptions& options) {
  if (!(options.tol > 0) || options.max_iterations < 1 || options.max_halvings < 0)
    throw InputError("Newton: tol must be > 0, max_iterations >= 1 and max_halvings >= 0");
  NewtonResult result;
  Eigen::VectorXd g, dx, x_trial, g_trial;
  problem.setup(x, &g);
  double gn = g.norm();
  const double g0 = gn;
  result.residuals.push_back(gn);
  if (!std::isfinite(gn)) throw SolverError("Newton: the residual at the initial guess is not finite");
  if (gn == 0 && !options.single_iteration) return result;
  int stalls = 0;  // consecutive iterations that did not halve ||g||
  for (;;) {
    dx = -g;
    problem.solve(dx);
    ++result.iterations;
    if (options.single_iteration) {
      x += dx;
      break;
    }
    // Backtracking (see the header): the full update is taken whenever it
    // reduces the potential or the residual, so quadratic convergence near
    // the solution is untouched, while violent first iterations (an
    // inverted start, a large load step) are kept from throwing x far off.
    double pi = 0, pi_trial = 0;
    const double slope = g.dot(dx);
    const bool use_merit = slope < 0 && problem.merit(x, pi) && std::isfinite(pi);
    double alpha = 1;
    for (int halvings = 0;; ++halvings) {
      x_trial = x + alpha * dx;
      problem.residual(x_trial, g_trial);
      const double trial = g_trial.norm();
      const bool decreases =
          std::isfinite(trial) &&
          (trial < (1 - 1e-4 * alpha) * gn ||
           (use_merit && problem.merit(x_trial, pi_trial) && pi_trial <= pi + 1e-4 * alpha * slope));
      if (decreases || halvings == options.max_halvings) {
        gn = trial;
        result.line_search_halvings += halvings;
        break;
      }
      alpha *= 0.5;
    }
    x.swap(x_trial);
    g.swap(g_trial);
    stalls = gn > 0.5 * result.residuals.back() ? stalls + 1 : 0;
    result.residuals.push_back(gn);
    if (!std::isfinite(gn)) throw SolverError("Newton: the residual is not finite");
    if (gn <= options.tol * g0 || gn == 0) break;
    if (stalls >= 3 && gn <= options.stall_factor * options.tol * g0) {
      result.stalled = true;
      break;
    }
    if (result.iterations >= options.max_iterations) {
      std::ostringstream s;
      s << "Newton did not converge in " << options.max_iterations << " iterations (residual " << gn
        << ", initial " << g0 << ", tol " << options.tol << ")";
      throw SolverError(s.str());
    }
    problem.setup(x, nullptr);
  }
  if (!x.allFinite()) throw StateError("Newton: the solution is not finite");
  return result;
}

}  // namespace bbfem
