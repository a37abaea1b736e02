// The one interface the scene runner drives every time integrator through:
// advance the state to the next output time, report counters.
#pragma once

#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/scene/scene.hpp>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <memory>
#include <string>

namespace bbfem {

/// Counters of an integrator (those it does not have stay 0). Force,
/// rotation and SVD counts live in MechanicalCounters.
struct StepperStatus {
  long steps = 0;
  long newton_iterations = 0;
  long jacobian_evaluations = 0;  // Newton-matrix (re)evaluations
  long linear_setups = 0;         // factorizations
  long error_test_failures = 0;
  long convergence_failures = 0;
  double last_step = 0;
  int last_order = 0;
  double seconds_factorization = 0;
  double seconds_solve = 0;
};

class Stepper {
 public:
  virtual ~Stepper() = default;
  virtual std::string method() const = 0;
  /// Advances (u, v), free DOFs, from the current time to t_out. Throws
  /// std::runtime_error (with the counters in the message) when the
  /// integrator fails.
  virtual void advance_to(double t_out, Eigen::VectorXd& u, Eigen::VectorXd& v) = 0;
  virtual double time() const = 0;
  /// Energy dissipated by the physical damping from t = 0 to time(),
  /// int v . D(u) v dt, integrated over every internal step to the
  /// integrator's own accuracy (0 without damping). See the steppers for
  /// the quadrature each uses.
  virtual double dissipated() const = 0;
  virtual StepperStatus status() const = 0;
  /// The method's settings as they are used, for stats.json.
  virtual nlohmann::json settings() const = 0;
};

/// The stepper of integrator.method (implicit-euler, ida or arkode) on the
/// system, starting at t = 0 from (u0, v0). The system and solver must
/// outlive it.
std::unique_ptr<Stepper> make_stepper(const IntegratorSpec& spec, MechanicalSystem& system,
                                      LinearSolver& solver, const Eigen::VectorXd& u0,
                                      const Eigen::VectorXd& v0);

}  // namespace bbfem
