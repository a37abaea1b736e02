// The one interface every time integrator implements (implicit Euler, IDA,
// ARKODE), with one meaning of the state for all of them:
//
//   State s{0.0, u0, v0};
//   auto integrator = make_integrator(IdaOptions{...}, system);
//   integrator->step_to(s, 0.1);   // s is now the state at t = 0.1
//
// step_to(state, t_out) integrates from `state` (its t, u and v) to t_out
// and leaves the result in `state`. Passing back exactly the state the last
// call returned continues the integration (an adaptive method keeps its step
// size and history); any other state (changed u or v, another t) starts the
// integration afresh from that state, as a new initial value problem.
//
// Settings are plain per-method structs (ImplicitEulerOptions, IdaOptions,
// ArkodeOptions) validated before any work; summary() returns the counters.
#pragma once

#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/util/error.hpp>

#include <Eigen/Core>

#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace bbfem {

/// Time and state over the free DOFs (displacement u, velocity v).
struct State {
  double t = 0;
  Eigen::VectorXd u, v;
};

/// Counters of an integrator, cumulative over its life (those a method does
/// not have stay 0). Force, rotation and SVD counts live in the system's
/// MechanicalCounters; linear-solver phases in LinearSolverStats.
struct IntegratorSummary {
  long steps = 0;
  long newton_iterations = 0;
  long jacobian_evaluations = 0;  // Newton-matrix (re)evaluations
  long linear_setups = 0;         // factorizations of the effective matrix
  long linear_iterations = 0;     // of an iterative linear solver (0 for direct ones)
  long error_test_failures = 0;
  long convergence_failures = 0;
  long restarts = 0;              // step_to calls that started afresh from a new state
  long step_cuts = 0;             // fixed-step schemes: failed steps retried as two halves
  long fallback_steps = 0;        // fixed-step schemes: steps at the floor taken by the fallback
  long recoverable_failures = 0;  // IDA, ARKODE: callbacks that asked for a smaller step (StateError)
  double last_step = 0;
  int last_order = 0;
  double seconds_factorization = 0;
  double seconds_solve = 0;
};

/// An integrator that failed (Newton did not converge, a step below the
/// floor, the step budget spent, a state that stopped being finite). The
/// message names the method, the time and the counters; summary() and t()
/// hold them.
class IntegrationError : public SolverError {
 public:
  IntegrationError(const std::string& message, double t, const IntegratorSummary& summary)
      : SolverError(message), t_(t), summary_(summary) {}
  double t() const { return t_; }
  const IntegratorSummary& summary() const { return summary_; }

 private:
  double t_ = 0;
  IntegratorSummary summary_;
};

class TimeIntegrator {
 public:
  virtual ~TimeIntegrator() = default;
  /// The scene's name of the method: "implicit-euler", "ida", "arkode".
  virtual std::string method() const = 0;

  /// Integrates from `state` to t_out (>= state.t) and leaves the state at
  /// t_out in `state` (see the file comment for when it continues and when
  /// it restarts). Throws IntegrationError when the method fails; the state
  /// is then left at the last time it reached.
  virtual void step_to(State& state, double t_out) = 0;

  /// Energy dissipated by the physical damping since the integrator was
  /// made, int v . D(u) v dt over every internal step, to the method's own
  /// accuracy (0 without damping).
  virtual double dissipated() const = 0;
  virtual IntegratorSummary summary() const = 0;
  /// The bbfem solver of the effective matrix (for its statistics), or
  /// null when SUNDIALS' own solver does the Newton solves (full2n).
  virtual const LinearSolver* linear_solver() const = 0;

  /// ||M a + D v + f(u) - f_ext||_2 [N] at the end of the last step the
  /// method accepted, with the method's own acceleration there: how well
  /// its last nonlinear solve satisfied the equations of motion (implicit
  /// Euler: a = (v+ - v) / h, the Newton residual over h; IDA: the
  /// corrector's y' at its current time). NaN when the method has no such
  /// residual (ARKODE: an ODE method, whose stage equations it does not
  /// expose) or has taken no step. Evaluates the forces once (counted by
  /// the system): call it after the run, not between steps.
  virtual double residual_norm() { return std::numeric_limits<double>::quiet_NaN(); }

  /// A method's state beyond (t, u, v) that a checkpoint must keep for a
  /// bitwise continuation (empty for implicit Euler, IDA and ARKODE: the
  /// SUNDIALS methods restart from (t, u, v)). restore_private_state(p)
  /// makes the next step_to continue from its state with p.
  virtual Eigen::VectorXd private_state() const { return {}; }
  virtual void restore_private_state(const Eigen::VectorXd& /*private_state*/) {}
};

/// Called with the state at every output time (the start included) and the
/// integrator; returning false stops integrate() there.
using Observer = std::function<bool(const State& state, const TimeIntegrator& integrator)>;

/// Output times t0 + k * every, k = 1, 2, ..., ceil((t_end - t0) / every)
/// (less 1e-9 intervals of slack), the last one clipped to t_end.
std::vector<double> output_times(double t0, double t_end, double every);

/// Calls observer(state) at state.t, then steps to each of `times`
/// (increasing, after state.t) and calls the observer after each. Returns
/// false when the observer stopped it, true when it reached the last time.
bool integrate(TimeIntegrator& integrator, State& state, const std::vector<double>& times,
               const Observer& observer);

}  // namespace bbfem
