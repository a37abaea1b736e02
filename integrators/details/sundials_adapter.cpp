#include <bbfem/integrators/details/sundials_adapter.hpp>

#include <bbfem/integrators/velocity_tolerance.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

namespace bbfem::sundials {

namespace {

IntegratorSummary& operator+=(IntegratorSummary& a, const IntegratorSummary& b) {
  a.steps += b.steps;
  a.newton_iterations += b.newton_iterations;
  a.jacobian_evaluations += b.jacobian_evaluations;
  a.linear_setups += b.linear_setups;
  a.linear_iterations += b.linear_iterations;
  a.error_test_failures += b.error_test_failures;
  a.convergence_failures += b.convergence_failures;
  a.seconds_factorization += b.seconds_factorization;
  a.seconds_solve += b.seconds_solve;
  return a;
}

}  // namespace

void validate_common(const std::string& options, const CommonSettings& o) {
  const auto require = [&](bool ok, const char* field, const std::string& what) {
    if (!ok) throw InputError(options + "::" + field + ": " + what, {}, 0, field);
  };
  const auto finite = [](double x) { return std::isfinite(x); };
  require(o.rtol > 0 && finite(o.rtol), "rtol", "must be > 0 and finite");
  require(o.atol > 0 && finite(o.atol), "atol", "must be > 0 and finite");
  require(o.atol_velocity >= 0 && finite(o.atol_velocity), "atol_velocity",
          "must be > 0 and finite, or 0 for the default (see velocity_tolerance.hpp)");
  require(o.max_step >= 0 && finite(o.max_step), "max_step", "must be >= 0 (0: no limit)");
  require(o.min_step >= 0 && finite(o.min_step), "min_step", "must be >= 0 (0: no floor)");
  std::ostringstream max_step;
  max_step << "must be <= max_step (" << o.max_step << ")";
  require(o.max_step == 0 || o.min_step <= o.max_step, "min_step", max_step.str());
  require(o.max_steps >= 1, "max_steps", "must be >= 1");
}

std::string take_flag_name(char* name) {
  std::string s = name ? name : "?";
  std::free(name);
  return s;
}

namespace {
CommonSettings with_default_tolerance(CommonSettings s, const Model& model) {
  if (s.atol_velocity == 0) s.atol_velocity = default_atol_velocity(model, s.atol);
  return s;
}
}  // namespace

Adapter::Adapter(MechanicalSystem& s, std::string name, const CommonSettings& common)
    : system(s),
      n(s.size()),
      settings(with_default_tolerance(common, s.model())),
      context(make_context()),
      name_(std::move(name)) {
  y = make_vector(2 * n, context.get());
  abs_tolerances = make_vector(2 * n, context.get());
  view(abs_tolerances.get()) << Eigen::VectorXd::Constant(n, settings.atol),
      Eigen::VectorXd::Constant(n, settings.atol_velocity);
  if (system.has_damping()) dense_y = make_vector(2 * n, context.get());
}

Adapter::~Adapter() = default;

void Adapter::at_time(double t) { system.set_time(t, t >= segment_end_ ? Side::before : Side::after); }

double Adapter::next_breakpoint(double t) const {
  const std::vector<double>& b = system.breakpoints();
  const auto it = std::upper_bound(b.begin(), b.end(), t);
  return it == b.end() ? std::numeric_limits<double>::infinity() : *it;
}

void Adapter::start_segment(double t, bool first) {
  segment_end_ = next_breakpoint(t);
  at_time(t);
  start(t, first);
  // A stop time survives a re-initialisation (and SUNDIALS 6.4 cannot
  // clear one): past the last breakpoint, one beyond any time.
  if (std::isfinite(segment_end_)) set_stop_time(segment_end_);
  else if (!system.breakpoints().empty()) set_stop_time(std::numeric_limits<double>::max());
}

void Adapter::forces(double t, const double* y_data) {
  const Eigen::Map<const Eigen::VectorXd> yv(y_data, 2 * n);
  require_finite(yv);
  at_time(t);
  u = yv.head(n);
  v = yv.tail(n);
  system.internal_force(u, f);  // refreshes the rotations
  require_inverted_at_most(system, settings.max_inverted_elements);
  work = f - system.external_force();
  if (system.has_damping()) {
    system.damping_force(u, v, damping);
    work += damping;
  }
}

bool Adapter::update_tangent(const double* y_data, bool reuse) {
  if (reuse && tangent_valid) return false;
  if (system.is_linear() && tangent_valid) return true;  // K never changes
  const Eigen::Map<const Eigen::VectorXd> yv(y_data, 2 * n);
  require_finite(yv);
  u = yv.head(n);
  system.internal_force_and_tangent(u, f, K);
  tangent_valid = true;
  return true;
}

IntegratorSummary Adapter::summary() const {
  IntegratorSummary s = carried_;
  if (started_) {
    const IntegratorSummary now = integrator_counters();
    s += now;
    s.last_step = now.last_step;
    s.last_order = now.last_order;
  }
  add_linear_counters(s);
  s.restarts = restarts_;
  s.recoverable_failures = guard.recoverable_failures();
  return s;
}

void Adapter::fail(const char* function, int flag) {
  const double t = started_ ? current_time() : last_.t;
  const IntegratorSummary s = summary();
  // ARKODE returns a failure at the floor without a message of its own.
  if (started_ && settings.min_step > 0 && flag != too_much_work_flag() &&
      current_step() <= settings.min_step * (1 + 1e-9)) {
    std::ostringstream floor;
    floor << (message.text.empty() ? "" : "; ") << "the step is at its floor min_step = " << settings.min_step
          << " (integrator.min_step)";
    message.text += floor.str();
  }
  throw IntegrationError(solve_failure(function, flag, flag_name(flag), t, s, message, guard), t, s);
}

long Adapter::total_steps() const { return carried_.steps + (started_ ? current_steps() : 0); }

namespace {
std::string budget_spent(long max_steps) {
  return "the step budget of " + std::to_string(max_steps) +
         " steps (max_steps, counted over the whole run) is spent; raise integrator.max_steps, or loosen "
         "rtol, atol or atol_velocity";
}
}  // namespace

void Adapter::fail_unreachable(const std::string& why) {
  const double t = started_ ? current_time() : last_.t;
  throw IntegrationError(name_ + ": " + why, t, summary());
}

void Adapter::solve(double t_out, bool one_step, double* t_reached) {
  // SUNDIALS limits the steps of one call: give it what is left of the run's
  // budget, so that max_steps bounds the whole run.
  const long left = settings.max_steps - total_steps();
  if (left <= 0) {
    // As SUNDIALS would report it (one-step mode takes one step a call).
    message.text = budget_spent(settings.max_steps);
    fail(solve_function(), too_much_work_flag());
  }
  set_step_limit(left);
  const int flag = advance(t_out, one_step, t_reached);
  guard.rethrow_if_any();
  if (flag == too_much_work_flag()) message.text = budget_spent(settings.max_steps);
  if (flag < 0) fail(solve_function(), flag);
}

/// ONE_STEP steps until t_n >= t_out, adding the damping work of each
/// step's part in [t_done, t_out] (the rest of the last step is added by
/// the next call), failing when the step budget is spent; then the normal
/// mode returns y(t_out) from the interpolant without stepping, so the
/// steps and outputs are those of the normal mode.
void Adapter::step_with_dissipation(double t_out, double* t_reached) {
  const auto dense_at = [&](double tq, N_Vector out) {
    const int flag = dense(tq, out);
    guard.rethrow_if_any();  // ARKODE's Hermite interpolant of degree > 3 evaluates fi
    if (flag < 0) fail(dense_function(), flag);
    at_time(tq);  // the dissipation at tq (a moving clamp's velocity there)
  };
  for (;;) {
    const double tn = current_time();
    if (tn > ledger_.t_done) {
      const double b = std::min(tn, t_out);
      ledger_.dissipated += damping_work(system, ledger_.t_done, b, dense_at, dense_y.get());
      ledger_.t_done = b;
    }
    if (tn >= t_out) break;
    double t_step = 0;
    solve(t_out, true, &t_step);
  }
  if (t_out == segment_end_ && stopped_at(t_out)) {
    dense_at(t_out, y.get());  // at the stop time: a normal-mode call there is refused
    *t_reached = t_out;
    return;
  }
  solve(t_out, false, t_reached);
}

bool Adapter::stopped_at(double t) const {
  return started_ && current_time() >= t - 1e-12 * std::max(1.0, std::abs(t));
}

void Adapter::step_to(State& state, double t_out) {
  if (state.u.size() != n || state.v.size() != n)
    throw InputError(name_ + ": step_to: the state has " + std::to_string(state.u.size()) + " displacements and " +
                     std::to_string(state.v.size()) + " velocities, expected " + std::to_string(n) +
                     " (the free DOFs)");
  if (!(t_out >= state.t))
    throw InputError(name_ + ": step_to: t_out = " + std::to_string(t_out) + " is before the state's t = " +
                     std::to_string(state.t));
  const bool continues = started_ && state.t == last_.t && state.u == last_.u && state.v == last_.v;
  if (!continues) {
    view(y.get()) << state.u, state.v;
    if (started_) {
      carried_ += integrator_counters();
      ++restarts_;
    }
    start_segment(state.t, !started_);
    started_ = true;
    ledger_.t_done = state.t;
  }
  if (t_out > state.t && settings.max_step > 0) {
    // Steps of at most max_step cannot reach t_out within the budget: say
    // so now rather than after the budget's worth of steps.
    const double needed = std::ceil((t_out - state.t) / settings.max_step * (1 - 1e-12));
    const long left = settings.max_steps - total_steps();
    if (needed > left) {
      std::ostringstream why;
      why << "max_step = " << settings.max_step << " needs at least " << needed << " steps from t = " << state.t
          << " to t = " << t_out << ", more than the " << left << " left of the step budget (max_steps "
          << settings.max_steps << "); raise integrator.max_steps or integrator.max_step";
      fail_unreachable(why.str());
    }
  }
  if (t_out > state.t) {
    message.text.clear();
    double t_reached = state.t;
    try {
      for (;;) {
        // Up to t_out or the breakpoint before it, where the integrator stops.
        const double target = std::min(t_out, segment_end_);
        if (system.has_damping()) {
          step_with_dissipation(target, &t_reached);
        } else if (target == segment_end_ && stopped_at(target)) {
          // An earlier call stepped onto this stop time already (returning
          // an earlier t_out from the interpolant), and a solve call there
          // is refused: y at it is the interpolant's value at t_n.
          const int flag = dense(target, y.get());
          guard.rethrow_if_any();
          if (flag < 0) fail(dense_function(), flag);
          t_reached = target;
        } else {
          solve(target, false, &t_reached);  // steps past t_out (not past a stop time) and interpolates y(t_out)
        }
        if (target < segment_end_) break;
        // At a breakpoint: a slope of a load or of a motion changes (a
        // moving clamp's velocity jumps), so restart there, from the state
        // reached, as a new initial value problem (IDA: consistent y' on the
        // new segment).
        carried_ += integrator_counters();
        start_segment(target, false);
        ledger_.t_done = target;
        if (t_out <= target) break;
      }
    } catch (...) {
      // The state at the last time the integrator reached; passing it
      // back restarts from there.
      const auto yv = view(y.get());
      state.t = current_time();
      state.u = yv.head(n);
      state.v = yv.tail(n);
      last_.t = std::numeric_limits<double>::quiet_NaN();
      throw;
    }
  }
  const auto yv = view(y.get());
  state.t = t_out;
  state.u = yv.head(n);
  state.v = yv.tail(n);
  last_ = state;
}

Eigen::VectorXd Adapter::multiply_with(SUNMatrix A, const Eigen::VectorXd& x) {
  Vector xv = make_vector(x.size(), context.get()), out = make_vector(x.size(), context.get());
  view(xv.get()) = x;
  check(SUNMatMatvec(A, xv.get(), out.get()), "SUNMatMatvec");
  return view(out.get());
}

Eigen::VectorXd Adapter::solve_with(SUNLinearSolver S, SUNMatrix A, const Eigen::VectorXd& b) {
  check(SUNLinSolInitialize(S), "SUNLinSolInitialize");
  check(SUNLinSolSetup(S, A), "SUNLinSolSetup");
  Vector bv = make_vector(b.size(), context.get()), xv = make_vector(b.size(), context.get());
  view(bv.get()) = b;
  check(SUNLinSolSolve(S, A, xv.get(), bv.get(), 0.0), "SUNLinSolSolve");
  guard.rethrow_if_any();
  return view(xv.get());
}

}  // namespace bbfem::sundials
