#include <bbfem/linalg/newton.hpp>

#include <bbfem/util/error.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace bbfem {

namespace {

constexpr double kArmijo = 1e-4;
/// Relative round-off of a potential evaluated as a sum of element energies
/// (see the header): changes below it are noise.
constexpr double kMeritRoundoff = 1e-10;

std::string describe(double gn, double g0, const NewtonOptions& o, double floor) {
  std::ostringstream s;
  s << "residual " << gn << ", initial " << g0 << ", tol " << o.tol;
  if (floor > 0) s << ", absolute threshold " << floor;
  return s.str();
}

}  // namespace

NewtonResult solve_newton(NewtonProblem& problem, Eigen::VectorXd& x, const NewtonOptions& options) {
  if (!(options.tol > 0) || !(options.atol >= 0) || !(options.step_tol >= 0) || !(options.stall_factor >= 1) ||
      options.max_iterations < 1 || options.max_halvings < 0 || !(options.lag_ratio >= 0 && options.lag_ratio < 1))
    throw InputError(
        "Newton: tol must be > 0, atol and step_tol >= 0, stall_factor >= 1, max_iterations >= 1, "
        "max_halvings >= 0 and lag_ratio in [0, 1)");
  NewtonResult result;
  Eigen::VectorXd g, dx, x_trial, g_trial;
  const bool lag = options.lag_ratio > 0 && !options.single_iteration;
  // Whether the matrix was set up at the current x (not lagged).
  bool fresh = true;
  const auto set_up_at_x = [&] {
    problem.setup(x, nullptr);
    ++result.setups;
    fresh = true;
  };
  if (lag && problem.reuse_setup(x, g)) {
    fresh = false;
  } else {
    problem.setup(x, &g);
    ++result.setups;
  }
  double gn = g.norm();
  const double g0 = gn;
  result.residuals.push_back(gn);
  if (!std::isfinite(gn)) throw SolverError("Newton: the residual at the initial guess is not finite");
  // The absolute threshold at the current x (the relative one is fixed).
  const auto absolute = [&] { return options.atol > 0 ? options.atol * problem.residual_scale(x) : 0.0; };
  double floor = options.single_iteration ? 0.0 : absolute();
  if (!options.single_iteration && (gn == 0 || gn <= floor)) {
    result.converged_by = NewtonTest::absolute;
    return result;
  }
  const auto threshold = [&] { return std::max(options.tol * g0, floor); };
  int stalls = 0;  // consecutive iterations that did not halve ||g||
  for (;;) {
    dx = -g;
    problem.solve(dx);
    ++result.iterations;
    if (options.single_iteration) {
      x += dx;
      result.converged_by = NewtonTest::single_iteration;
      break;
    }
    if (!dx.allFinite() && !fresh) {  // a lagged matrix: retry with one set up at x
      set_up_at_x();
      continue;
    }
    if (!dx.allFinite()) throw SolverError("Newton: the update is not finite (" + describe(gn, g0, options, floor) + ")");
    // The update test needs Newton's quadratic convergence (the error left
    // after a small update is of its square): with a lagged matrix the
    // residual tests decide, or the next iteration with a fresh matrix.
    if (fresh && options.step_tol > 0 && dx.norm() <= options.step_tol * x.norm()) {
      // x no longer moves: take the update (whatever the residual's noise
      // says about it) and stop.
      x += dx;
      problem.residual(x, g);
      result.residuals.push_back(g.norm());
      result.converged_by = NewtonTest::update;
      break;
    }
    // Backtracking (see the header): the full update is taken whenever it
    // reduces the merit function, so quadratic convergence near the
    // solution is untouched, while violent first iterations (an inverted
    // start, a large load step) are kept from throwing x far off.
    double pi = 0, pi_trial = 0;
    const double slope = g.dot(dx);
    if (!fresh && slope >= 0 && problem.merit(x, pi)) {  // a lagged matrix that does not descend
      set_up_at_x();
      continue;
    }
    const bool use_merit = slope < 0 && problem.merit(x, pi) && std::isfinite(pi);
    double alpha = 1, trial = 0;
    bool accepted = false;
    int halvings = 0;
    for (;; ++halvings) {
      x_trial = x + alpha * dx;
      bool evaluated = true;
      try {
        problem.residual(x_trial, g_trial);
      } catch (const StateError&) {
        evaluated = false;  // e.g. a non-finite force: try a shorter update
      }
      trial = evaluated ? g_trial.norm() : NAN;
      if (std::isfinite(trial)) {
        const bool residual_decreases = trial < (1 - kArmijo * alpha) * gn;
        if (use_merit) {
          if (problem.merit(x_trial, pi_trial) && std::isfinite(pi_trial)) {
            const double noise = kMeritRoundoff * std::max(std::abs(pi), std::abs(pi_trial));
            accepted = pi_trial <= pi + kArmijo * alpha * slope || (pi_trial <= pi + noise && residual_decreases);
          }
        } else {
          accepted = residual_decreases;
        }
      }
      if (accepted || halvings == options.max_halvings) break;
      alpha *= 0.5;
    }
    result.line_search_halvings += halvings;
    if (!accepted && !fresh) {  // a lagged matrix: retry with one set up at x
      set_up_at_x();
      continue;
    }
    if (!accepted) {
      if (gn <= options.stall_factor * threshold()) {  // on the floor already: x is as good as it gets
        result.converged_by = NewtonTest::stall;
        result.stalled = true;
        break;
      }
      std::ostringstream s;
      s << "Newton: the line search found no decrease of the " << (use_merit ? "potential" : "residual norm")
        << " in " << options.max_halvings << " halvings at iteration " << result.iterations << " ("
        << describe(gn, g0, options, floor) << ")";
      throw SolverError(s.str());
    }
    x.swap(x_trial);
    g.swap(g_trial);
    stalls = trial > 0.5 * gn ? stalls + 1 : 0;
    const double rate = trial / gn;
    gn = trial;
    result.residuals.push_back(gn);
    floor = absolute();
    if (gn == 0 || gn <= options.tol * g0) {
      result.converged_by = NewtonTest::relative;
      break;
    }
    if (gn <= floor) {
      result.converged_by = NewtonTest::absolute;
      break;
    }
    if (stalls >= 3 && gn <= options.stall_factor * threshold()) {
      result.converged_by = NewtonTest::stall;
      result.stalled = true;
      break;
    }
    if (result.iterations >= options.max_iterations) {
      std::ostringstream s;
      s << "Newton did not converge in " << options.max_iterations << " iterations ("
        << describe(gn, g0, options, floor) << ")";
      throw SolverError(s.str());
    }
    // Lagged: set up afresh when the rate is above lag_ratio, or too slow
    // to reach the threshold in the iterations that are left.
    const int left = options.max_iterations - result.iterations;
    if (!lag || rate > options.lag_ratio || gn * std::pow(rate, left) > threshold() || !problem.may_lag())
      set_up_at_x();
    else
      fresh = false;
  }
  if (!x.allFinite()) throw StateError("Newton: the solution is not finite");
  return result;
}

}  // namespace bbfem
