// What every fixed-step scheme (implicit Euler, generalized-alpha, a user's
// own) shares: the clock of step_to, step cutting, the step budget and the
// clock's counters. A scheme implements attempt_step(u, v, h), one step of
// size h that either succeeds or throws; this class does the rest:
//
// Time: step_to takes nominal steps of size dt from the state's time; an
// output time that is not a multiple of dt is reached by the first step
// that passes it (within a thousandth of a step), so the step sequence
// never depends on the output times. Nominal steps are counted from the
// time of the latest (re)start, so no round-off accumulates in t.
//
// Step cutting: a step whose attempt throws a SolverError (Newton did not
// converge) or a StateError (the equations cannot be evaluated there) is
// retried from the same state, u, v and private_state() restored, as two
// steps of half the size, each of them cut again when it fails, down to
// dt / 2^max_cuts (the step floor); then the next nominal step is dt again.
// Every halving counts one step cut. A step that fails at the floor is
// given to the scheme's fallback_step (unless StepControl::fallback is
// off), a last resort that needs no convergence (implicit Euler: its
// linearized one-solve step), counted in IntegratorSummary::fallback_steps;
// when the scheme has none, or it fails too, the run ends with an IntegrationError naming the time, the step and
// the failures, and the state is left at the start of the sub-step that
// failed (its time in the error and in the state). InputError is never
// retried.
//
// Step budget: more than max_steps accepted steps (cut steps each count)
// over the integrator's life end the run with an IntegrationError.
#pragma once

#include <bbfem/integrators/time_integrator.hpp>

#include <Eigen/Core>

#include <string>

namespace bbfem {

/// The fixed-step schemes' step cutting and step budget.
struct StepControl {
  int max_cuts = 5;           // >= 0: the step floor is dt / 2^max_cuts
  long max_steps = 1000000;   // >= 1: accepted steps over the run
  bool fallback = true;       // a step that fails at the floor goes to fallback_step
};

class FixedStepIntegrator : public TimeIntegrator {
 public:
  void step_to(State& state, double t_out) final;
  /// Advances (u, v) by one nominal step of size dt, cut as needed (the
  /// time is the caller's; the method's private state goes along). On an
  /// IntegrationError (u, v) are those at its t.
  void step(Eigen::VectorXd& u, Eigen::VectorXd& v);

  /// The clock's counters (steps, step cuts, restarts, last step) and the
  /// method's (method_summary).
  IntegratorSummary summary() const final;
  void restore_private_state(const Eigen::VectorXd& private_state) final;

  /// The clock of step_to: the time of the latest (re)start and the nominal
  /// steps since. A checkpoint keeps it, and restore_clock after
  /// restore_private_state continues on the same step times bit for bit
  /// (the loads' time functions and a moving clamp are evaluated at them).
  double clock_start() const { return t_start_; }
  long clock_steps() const { return steps_since_start_; }
  void restore_clock(double t_start, long steps_since_start);

  double dt() const { return dt_; }
  const StepControl& step_control() const { return control_; }

 protected:
  /// Throws InputError for dt <= 0, max_cuts < 0 or max_steps < 1, with
  /// `name` (the method's name for messages) in front.
  FixedStepIntegrator(std::string name, double dt, const StepControl& control);

  /// One step of size h from (u, v). On success, updates u, v and the
  /// private state (and only then anything the method accumulates); on
  /// failure, throws SolverError or StateError (their contents are
  /// restored by the caller).
  virtual void attempt_step(Eigen::VectorXd& u, Eigen::VectorXd& v, double h) = 0;
  /// The last resort for a step of size h that failed at the step floor,
  /// from the restored (u, v): returns true when it took the step (updating
  /// u, v and the private state as attempt_step does), false when the
  /// method has none (the default); may throw SolverError or StateError.
  virtual bool fallback_step(Eigen::VectorXd& /*u*/, Eigen::VectorXd& /*v*/, double /*h*/) { return false; }
  /// Called when step_to starts afresh from a state (the first call and
  /// every restart), before its first step: e.g. the initial acceleration.
  virtual void start(const State& /*state*/) {}
  /// Sets a private state saved by private_state() (default: none).
  virtual void set_private_state(const Eigen::VectorXd& /*private_state*/) {}
  /// The method's own counters (Newton, factorizations, failures, order).
  virtual void method_summary(IntegratorSummary& summary) const = 0;

  /// The time at which the current step starts (for messages).
  double step_time() const { return t_step_; }

 private:
  // Advances by h, cut down to depth max_cuts.
  void advance(Eigen::VectorXd& u, Eigen::VectorXd& v, double h, int depth);

  std::string name_;
  double dt_;
  StepControl control_;
  long steps_ = 0;
  long step_cuts_ = 0;
  long fallback_steps_ = 0;
  double last_step_ = 0;
  double t_step_ = 0;
  // Where step_to's clock stands: the last state it returned, and the time
  // and nominal step count since the latest (re)start.
  State last_;
  double t_start_ = 0;
  long steps_since_start_ = 0;
  long restarts_ = 0;
  bool started_ = false;
  bool resume_ = false;  // restore_private_state: the next step_to continues
  bool clock_restored_ = false;  // restore_clock: the resumed step_to keeps the clock
};

}  // namespace bbfem
