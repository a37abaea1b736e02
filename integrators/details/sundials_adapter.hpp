// What the IDA and ARKODE adapters share beyond the plumbing of
// sundials_support.hpp: the state semantics of TimeIntegrator::step_to
// (continue from the state the last call returned, restart from any other),
// the stepping loop that integrates the damping work over every internal
// step, the failure that names the function, its flag and the counters, the
// force and tangent evaluations behind the residual / right-hand side and the
// Newton matrices, the summary that stays cumulative over restarts, the
// tolerance vector [atol; atol_velocity] and the step budget of the whole
// run: SUNDIALS limits the steps of one solver call, so each call gets what
// is left of max_steps (and a t_out that steps of max_step cannot reach
// within it fails before stepping).
//
// Each adapter derives from Adapter (its Impl) and supplies the hooks: how
// to (re)start at a state, one call of its solve function, its current
// time, step count, dense output, counters and flag names.
#pragma once

#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/integrators/details/sundials_support.hpp>
#include <bbfem/integrators/time_integrator.hpp>

#include <Eigen/Core>

#include <limits>

#include <string>

namespace bbfem::sundials {

/// The settings IDA and ARKODE share (fields of IdaOptions and ArkodeOptions
/// of the same names).
struct CommonSettings {
  double rtol = 0, atol = 0;
  double atol_velocity = 0;  // 0: default_atol_velocity(model, atol)
  double max_step = 0, min_step = 0;
  long max_steps = 0;        // the step budget of the integrator's life
  int max_inverted_elements = -1;
};

template <class Options>
CommonSettings common_settings(const Options& o) {
  return {o.rtol, o.atol, o.atol_velocity, o.max_step, o.min_step, o.max_steps, o.max_inverted_elements};
}

/// Checks the settings both adapters have; InputError names the option as
/// "<options>::<field>" (options: "IdaOptions", "ArkodeOptions").
void validate_common(const std::string& options, const CommonSettings& settings);

/// The name SUNDIALS returns malloc'ed (IDAGetReturnFlagName,
/// ARKStepGetReturnFlagName), as a string; frees it.
std::string take_flag_name(char* name);

class Adapter {
 public:
  /// `name` ("IDA", "ARKODE") prefixes messages; `settings` (validated by
  /// the caller) are kept with atol_velocity = 0 replaced by its default.
  Adapter(MechanicalSystem& system, std::string name, const CommonSettings& settings);
  virtual ~Adapter();
  Adapter(const Adapter&) = delete;
  Adapter& operator=(const Adapter&) = delete;

  /// TimeIntegrator::step_to (see time_integrator.hpp).
  void step_to(State& state, double t_out);
  double dissipated() const { return ledger_.dissipated; }
  /// Counters of every (re)start so far plus the linear solver's.
  IntegratorSummary summary() const;

  MechanicalSystem& system;
  const int n;
  /// As given, with the default atol_velocity filled in.
  const CommonSettings settings;
  /// Test diagnostics: A x, and the solution of A x = b by S set up on A.
  Eigen::VectorXd multiply_with(SUNMatrix A, const Eigen::VectorXd& x);
  Eigen::VectorXd solve_with(SUNLinearSolver S, SUNMatrix A, const Eigen::VectorXd& b);

  CallbackGuard guard;
  ErrorMessage message;
  Context context;
  Vector y;        // [u; v], the state SUNDIALS integrates and returns
  Vector abs_tolerances;  // [atol ...; atol_velocity ...], for IDASVtolerances / ARKStepSVtolerances
  Vector dense_y;  // y(t) at the quadrature nodes, only with damping

  // Work space of the callbacks.
  Eigen::VectorXd u, v, f, work, damping;
  CscMatrix K;  // the tangent at the latest Jacobian evaluation
  bool tangent_valid = false;

  /// Sets the system's time to t (loads and prescribed motion), with the
  /// slopes of the segment being integrated: at the breakpoint that ends it,
  /// those before the kink.
  void at_time(double t);
  /// work = D v + f(u) - f_ext(t) at y = [u; v] (y of length 2n), the part
  /// of the residual both forms share; refreshes the rotations. Throws
  /// RecoverableError for a non-finite y or too many inverted elements.
  void forces(double t, const double* y_data);
  /// Evaluates K = K(u) of y (which refreshes a rotating D too) unless
  /// `reuse` and K is there; a linear material's K is evaluated once.
  /// Returns whether K is fresh.
  bool update_tangent(const double* y_data, bool reuse);
  /// Forgets K (for the diagnostics, which evaluate at other states).
  void invalidate_tangent() { tangent_valid = false; }

 protected:
  /// Initialises (first == true) or re-initialises the integrator at time
  /// t0 from the contents of y.
  virtual void start(double t0, bool first) = 0;
  /// One call of the solve function towards t_out, normal or one-step
  /// mode; returns its flag and the time reached.
  virtual int advance(double t_out, bool one_step, double* t_reached) = 0;
  /// y(t) within the last internal step into out; returns the flag.
  virtual int dense(double t, N_Vector out) = 0;
  virtual double current_time() const = 0;
  virtual long current_steps() const = 0;
  /// Makes the integrator stop exactly at t (IDASetStopTime, ARKStepSetStopTime).
  virtual void set_stop_time(double t) = 0;
  /// The step size being attempted (IDAGetCurrentStep, ARKStepGetCurrentStep).
  virtual double current_step() const = 0;
  /// Limits the steps of the next solve call (IDASetMaxNumSteps,
  /// ARKStepSetMaxNumSteps: SUNDIALS counts them per call).
  virtual void set_step_limit(long steps) = 0;
  /// The integrator's own counters since the latest (re)start.
  virtual IntegratorSummary integrator_counters() const = 0;
  /// linear_setups, linear_iterations and the phase times, cumulative.
  virtual void add_linear_counters(IntegratorSummary& summary) const = 0;
  virtual std::string flag_name(int flag) const = 0;
  virtual const char* solve_function() const = 0;  // "IDASolve", "ARKStepEvolve"
  virtual const char* dense_function() const = 0;  // "IDAGetDky", "ARKStepGetDky"
  virtual int too_much_work_flag() const = 0;

  /// Throws the IntegrationError of `function` that returned `flag`.
  [[noreturn]] void fail(const char* function, int flag);

 private:
  /// Steps taken over the integrator's life (every restart included).
  long total_steps() const;
  /// Throws the IntegrationError of a t_out the step budget cannot reach.
  [[noreturn]] void fail_unreachable(const std::string& why);
  /// One solve call with the per-call step limit set to what is left of the
  /// budget.
  void solve(double t_out, bool one_step, double* t_reached);
  void step_with_dissipation(double t_out, double* t_reached);

  /// Whether the integrator's internal time has reached t (a stop time).
  bool stopped_at(double t) const;
  /// The first breakpoint of the system after t (infinity when none).
  double next_breakpoint(double t) const;
  /// (Re)starts at t from y: the segment up to the next breakpoint, its stop time.
  void start_segment(double t, bool first);

  const std::string name_;
  bool started_ = false;
  /// The end of the segment between breakpoints being integrated: the
  /// integrator stops there and restarts (infinity: no breakpoint ahead).
  double segment_end_ = std::numeric_limits<double>::infinity();
  State last_;                 // what the last step_to returned
  IntegratorSummary carried_;  // integrator counters of the runs before the latest restart
  long restarts_ = 0;
  /// Damping work integrated up to t_done (the latest output time).
  struct {
    double t_done = 0;
    double dissipated = 0;
  } ledger_;
};

}  // namespace bbfem::sundials
