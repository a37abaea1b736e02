#include <bbfem/integrators/implicit_euler.hpp>

#include <bbfem/util/timer.hpp>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace bbfem {

ImplicitEuler::ImplicitEuler(MechanicalSystem& system, LinearSolver& solver, const ImplicitEulerOptions& options)
    : system_(system), solver_(solver), options_(options) {
  if (!(options.dt > 0)) throw std::invalid_argument("implicit Euler: dt must be > 0");
  if (!(options.tol > 0)) throw std::invalid_argument("implicit Euler: tol must be > 0");
  if (options.max_iterations < 1) throw std::invalid_argument("implicit Euler: max_iterations must be >= 1");
  solver_.analyze(system.model().pattern);
}

void ImplicitEuler::factor_effective_matrix(const Eigen::VectorXd& u) {
  const double h = options_.dt;
  // A linear material's K never changes: M + h D + h^2 K is factored once.
  if (system_.is_linear() && factored_once_) {
    system_.internal_force(u, f_);
    return;
  }
  system_.internal_force_and_tangent(u, f_, K_);
  system_.effective_matrix(1.0, h, h * h, K_, A_);
  Timer t;
  solver_.factor(A_);
  stats_.seconds_factorization += t.seconds();
  ++stats_.linear_setups;
  factored_once_ = true;
}

void ImplicitEuler::residual(const Eigen::VectorXd& u_new, const Eigen::VectorXd& v, const Eigen::VectorXd& w,
                             Eigen::VectorXd& g) {
  // g = M (w - v) + h (D(u+) w + f - f_ext), with f = f(u+) in f_, u+ = u + h w.
  const double h = options_.dt;
  system_.mass().multiply(w - v, g);
  system_.damping_force(u_new, w, work_);
  g += h * (work_ + f_ - system_.external_force());
}

void ImplicitEuler::step(Eigen::VectorXd& u, Eigen::VectorXd& v) {
  const double h = options_.dt;
  // Newton on g(w) for w = v+, from w = 0 (u+ = u): its first iteration is
  // the linearized scheme, where the step ends.
  Eigen::VectorXd w = Eigen::VectorXd::Zero(v.size());
  Eigen::VectorXd u_new = u, w_trial;
  factor_effective_matrix(u_new);
  residual(u_new, v, w, g_);
  double gn = g_.norm();
  const double g0 = gn;
  stats_.last_residuals.assign(1, gn);
  int iterations = 0;
  for (;;) {
    Timer t;
    dv_ = -g_;
    solver_.solve(dv_);
    stats_.seconds_solve += t.seconds();
    ++iterations;
    ++stats_.newton_iterations;
    if (!options_.full_newton) {
      w += dv_;
      u_new = u + h * w;
      break;
    }
    // Backtracking on ||g|| keeps Newton from being thrown far off by the
    // first iterations of violent steps (an inverted start): the full step
    // is taken whenever it reduces the residual, so the quadratic
    // convergence near the solution is untouched.
    double alpha = 1;
    for (int halvings = 0;; ++halvings) {
      w_trial = w + alpha * dv_;
      const Eigen::VectorXd u_trial = u + h * w_trial;
      system_.internal_force(u_trial, f_);
      residual(u_trial, v, w_trial, work2_);
      const double trial = work2_.norm();
      if ((std::isfinite(trial) && trial < (1 - 1e-4 * alpha) * gn) || halvings == kMaxHalvings) {
        gn = trial;
        break;
      }
      alpha *= 0.5;
    }
    w = w_trial;
    u_new = u + h * w;
    g_ = work2_;
    stats_.last_residuals.push_back(gn);
    if (!std::isfinite(gn)) throw std::runtime_error("implicit Euler: the Newton residual is not finite");
    if (gn <= options_.tol * g0 || gn == 0) break;
    if (iterations >= options_.max_iterations) {
      ++stats_.convergence_failures;
      std::ostringstream s;
      s << "implicit Euler: Newton did not converge in " << options_.max_iterations
        << " iterations (residual " << gn << ", initial " << g0 << ", tol " << options_.tol << ")";
      throw std::runtime_error(s.str());
    }
    factor_effective_matrix(u_new);
  }
  if (!u_new.allFinite() || !w.allFinite()) throw std::runtime_error("implicit Euler: the state is not finite");
  u = u_new;
  v = w;
  ++stats_.steps;
  stats_.iterations_per_step.push_back(iterations);
}

}  // namespace bbfem
