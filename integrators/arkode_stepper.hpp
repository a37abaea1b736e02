// ARKODE's ARKStep (SUNDIALS), fully implicit (DIRK/ESDIRK), on the
// equations of motion as a first-order system with a mass matrix, in
// y = [u; v] over the free DOFs:
//   [ I  0 ] y' = fi(t, y) = [ v                          ]
//   [ 0  M ]                 [ -(D v + f(u) - f_ext(t))   ]
// The mass matrix diag(I, M) is time-independent: its own sparse matrix and
// SUNLinSol_KLU, factored once (ARKStepSetMassLinearSolver, time_dep false).
// Jacobian of fi, in the 2n x 2n CSC pattern built once from the model's:
//   J = [  0    I ]
//       [ -K   -D ]
// Newton matrix of a stage, solved with SUNLinSol_KLU:
//   M_big - gamma J = [ I       -gamma I   ]
//                     [ gamma K  M + gamma D ]
// (eliminating du gives M + gamma D + gamma^2 K of DESIGN.md). The adapter
// hands ARKODE this matrix directly (ARKStepSetLinSysFn) rather than J
// (ARKStepSetJacFn): ARKODE would otherwise form M_big - gamma J itself with
// SUNMatScaleAdd, whose sparse version costs O((2n)^2) per setup whatever the
// pattern, and keep a saved copy of J; here the saved Jacobian is K alone.
// ARKODE decides when K is re-evaluated (the `jok` flag: every 51 steps,
// after a convergence failure, or when gamma changed much) and sets the
// Newton matrix up again when gamma changes by more than 20% or every 20
// steps; jacobian_every_step sets it up at every step with a fresh K
// (ARKStepSetLSetupFrequency(1), jok ignored).
//
// Each fi evaluation computes f(u) afresh, so the corotational rotations
// are refreshed at every Newton iteration.
//
// Output times: ARKStepEvolve in ARK_NORMAL mode steps past t_out and
// returns y(t_out) from ARKODE's dense output (Hermite interpolant), so the
// output times never change the step-size sequence.
//
// Dissipation (only with damping): ARKODE steps in ARK_ONE_STEP mode and the
// damping power v . D(u) v is integrated over every internal step by 3-point
// Gauss-Legendre on the dense output (ARKStepGetDky), clipped at t_out and
// the rest carried to the next call; y(t_out) then comes from ARK_NORMAL
// without a step, so steps and outputs are those of ARK_NORMAL.
#pragma once

#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/scene/scene.hpp>
#include <bbfem/integrators/stepper.hpp>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <vector>

namespace bbfem {

struct ArkodeOptions {
  double rtol = 1e-6;
  double atol = 1e-9;
  /// The implicit Butcher table by its SUNDIALS name (a DIRK table).
  std::string table = "ARKODE_ESDIRK436L2SA_6_3_4";
  double max_step = 0;    // ARKStepSetMaxStep; 0: no limit
  /// > 0: fixed steps of this size without error control (ARKStepSetFixedStep).
  double fixed_step = 0;
  long max_steps = 100000;  // ARKStepSetMaxNumSteps, per advance_to call
  bool jacobian_every_step = false;
  KluOrdering ordering = KluOrdering::amd;
  /// As IdaOptions::max_inverted_elements.
  int max_inverted_elements = -1;
};

/// The scene's settings: rtol, atol, table, max_step.
ArkodeOptions arkode_options(const IntegratorSpec& spec);

/// The implicit (DIRK) Butcher tables of SUNDIALS 6.4 by name.
const std::vector<std::string>& arkode_implicit_tables();

class ArkodeStepper final : public Stepper {
 public:
  /// Starts at t = 0 from (u0, v0). The system must outlive the stepper.
  /// Throws std::invalid_argument for invalid options; an unknown table is
  /// an error naming integrator.table and listing valid names.
  ArkodeStepper(MechanicalSystem& system, const ArkodeOptions& options, const Eigen::VectorXd& u0,
                const Eigen::VectorXd& v0);
  ~ArkodeStepper() override;
  ArkodeStepper(const ArkodeStepper&) = delete;
  ArkodeStepper& operator=(const ArkodeStepper&) = delete;

  std::string method() const override { return "arkode"; }
  /// As IdaStepper::advance_to, naming ARKStepEvolve.
  void advance_to(double t_out, Eigen::VectorXd& u, Eigen::VectorXd& v) override;
  double time() const override;
  double dissipated() const override;
  StepperStatus status() const override;
  nlohmann::json settings() const override;
  /// Order of the implicit method (the table's q).
  int order() const;

  /// Diagnostics through the code of the ARKODE callbacks (for tests): the
  /// right-hand side fi(t, y), dense copies of its Jacobian J, of the mass
  /// matrix diag(I, M) and of the Newton matrix M_big - gamma J.
  Eigen::VectorXd rhs(double t, const Eigen::VectorXd& y);
  Eigen::MatrixXd jacobian(double t, const Eigen::VectorXd& y);
  Eigen::MatrixXd mass_matrix();
  Eigen::MatrixXd newton_matrix(double t, const Eigen::VectorXd& y, double gamma);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bbfem
