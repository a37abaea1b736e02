#include <bbfem/integrators/fixed_step.hpp>

#include <bbfem/util/error.hpp>

#include <cmath>
#include <sstream>

namespace bbfem {

FixedStepIntegrator::FixedStepIntegrator(std::string name, double dt, const StepControl& control)
    : name_(std::move(name)), dt_(dt), control_(control) {
  if (!(dt > 0) || !std::isfinite(dt)) throw InputError(name_ + ": dt must be > 0");
  if (control.max_cuts < 0 || control.max_cuts > 30)
    throw InputError(name_ + ": max_step_cuts must be in [0, 30]");
  if (control.max_steps < 1) throw InputError(name_ + ": max_steps must be >= 1");
}

void FixedStepIntegrator::advance(Eigen::VectorXd& u, Eigen::VectorXd& v, double h, int depth) {
  if (steps_ >= control_.max_steps) {
    std::ostringstream s;
    s << name_ << ": the step budget of " << control_.max_steps << " steps (max_steps) is spent at t = "
      << t_step_ << "; raise integrator.max_steps or the step size";
    throw IntegrationError(s.str(), t_step_, summary());
  }
  const Eigen::VectorXd u0 = u, v0 = v, p0 = private_state();
  try {
    attempt_step(u, v, h);
  } catch (const InputError&) {
    throw;
  } catch (const IntegrationError&) {
    throw;
  } catch (const Error& e) {  // SolverError, StateError: cut the step
    u = u0;
    v = v0;
    if (p0.size()) set_private_state(p0);
    if (depth >= control_.max_cuts) {
      std::string fallback_failure;
      try {
        if (control_.fallback && fallback_step(u, v, h)) {
          ++fallback_steps_;
          ++steps_;
          last_step_ = h;
          return;
        }
      } catch (const InputError&) {
        throw;
      } catch (const Error& f) {
        u = u0;
        v = v0;
        if (p0.size()) set_private_state(p0);
        fallback_failure = std::string("; its fallback step failed too: ") + f.what();
      }
      std::ostringstream s;
      s << name_ << ": the step at t = " << t_step_ << " failed at the step floor h = " << h << " (dt / 2^"
        << depth << ", max_step_cuts " << control_.max_cuts << "): " << e.what() << fallback_failure;
      throw IntegrationError(s.str(), t_step_, summary());
    }
    ++step_cuts_;
    const double t0 = t_step_;
    advance(u, v, 0.5 * h, depth + 1);
    t_step_ = t0 + 0.5 * h;
    advance(u, v, 0.5 * h, depth + 1);
    t_step_ = t0;
    return;
  }
  ++steps_;
  last_step_ = h;
}

void FixedStepIntegrator::step(Eigen::VectorXd& u, Eigen::VectorXd& v) { advance(u, v, dt_, 0); }

void FixedStepIntegrator::step_to(State& state, double t_out) {
  if (state.u.size() != state.v.size())
    throw InputError(name_ + ": the state has " + std::to_string(state.u.size()) + " displacements and " +
                     std::to_string(state.v.size()) + " velocities");
  const bool continues = resume_ || (started_ && state.t == last_.t && state.u.size() == last_.u.size() &&
                                     state.u == last_.u && state.v == last_.v);
  if (!continues) {
    if (started_) ++restarts_;
  }
  if (!continues || (resume_ && !clock_restored_)) {
    t_start_ = state.t;
    steps_since_start_ = 0;
  }
  clock_restored_ = false;
  if (!continues) start(state);
  started_ = true;
  resume_ = false;
  while (t_start_ + steps_since_start_ * dt_ < t_out - 1e-3 * dt_) {
    t_step_ = t_start_ + steps_since_start_ * dt_;
    try {
      step(state.u, state.v);
    } catch (const IntegrationError& e) {
      // (u, v) stand at the start of the sub-step that failed: give the
      // state that time, so that it is consistent (passing it back restarts).
      state.t = e.t();
      throw;
    }
    ++steps_since_start_;
    state.t = t_start_ + steps_since_start_ * dt_;
  }
  last_ = state;
}

void FixedStepIntegrator::restore_clock(double t_start, long steps_since_start) {
  t_start_ = t_start;
  steps_since_start_ = steps_since_start;
  clock_restored_ = true;
}

void FixedStepIntegrator::restore_private_state(const Eigen::VectorXd& private_state) {
  set_private_state(private_state);
  resume_ = true;
}

IntegratorSummary FixedStepIntegrator::summary() const {
  IntegratorSummary s;
  method_summary(s);
  s.steps = steps_;
  s.step_cuts = step_cuts_;
  s.fallback_steps = fallback_steps_;
  s.restarts = restarts_;
  s.last_step = last_step_ > 0 ? last_step_ : dt_;
  return s;
}

}  // namespace bbfem
