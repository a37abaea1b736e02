// ARKODE's ARKStep (SUNDIALS), fully implicit (DIRK/ESDIRK), on the
// equations of motion as a first-order system with a mass matrix, in
// y = [u; v] over the free DOFs:
//   [ I  0 ] y' = fi(t, y) = [ v                          ]
//   [ 0  M ]                 [ -(D v + f(u) - f_ext(t))   ]
// Jacobian of fi:
//   J = [  0    I ]
//       [ -K   -D ]
// Newton matrix of a stage:
//   M_big - gamma J = [ I       -gamma I   ]
//                     [ gamma K  M + gamma D ]
// The adapter hands ARKODE this matrix through ARKStepSetLinSysFn rather
// than J (ARKStepSetJacFn): ARKODE would otherwise form M_big - gamma J
// itself with SUNMatScaleAdd and keep a saved copy of J; here the saved
// Jacobian is K alone. By default the stage systems go through the condensed
// seam (details/condensed_newton): du = b1 + gamma dv, and dv solves the
// n x n effective matrix (M + gamma D + gamma^2 K) dv = b2 - gamma K b1 of
// DESIGN.md with the bbfem LinearSolver, factored when ARKODE sets up (a
// matrix-based custom SUNLinearSolver, so ARKODE keeps its own lagging and
// solution scaling); the mass matrix diag(I, M) is then a matrix of the same
// seam (ARKODE requires system and mass matrices of one type), M factored
// once by a KLU of its own. full2n = true instead fills the 2n x 2n matrix
// in a CSC pattern built once and solves it with SUNLinSol_KLU, with the mass
// matrix its own sparse matrix and SUNLinSol_KLU factored once: the
// reference the condensed route is tested against.
//
// ARKODE decides when K is re-evaluated (the `jok` flag: every 51 steps,
// after a convergence failure, or when gamma changed much) and sets the
// Newton matrix up again when gamma changes by more than 20% or every 20
// steps; jacobian_every_step sets it up at every step with a fresh K
// (ARKStepSetLSetupFrequency(1), jok ignored).
//
// Error control: ARKStepSVtolerances, atol on u and atol_velocity on v (by
// default atol times a frequency of the mesh: velocity_tolerance.hpp);
// max_steps bounds the steps of the integrator's whole life and min_step is
// ARKStepSetMinStep, a floor at which a failing step ends the run.
//
// Each fi evaluation computes f(u) afresh, so the corotational rotations
// are refreshed at every Newton iteration.
//
// Output times: ARKStepEvolve in ARK_NORMAL mode steps past t_out and
// returns y(t_out) from ARKODE's dense output (Hermite interpolant), so the
// output times never change the step-size sequence.
//
// State: step_to integrates from the state it is given: the first call
// creates ARKStep at it, passing back the state the last call returned
// continues with ARKODE's step size, any other state re-initialises
// (ARKStepReInit, counted in summary().restarts). Counters stay cumulative
// over restarts.
//
// Dissipation (only with damping): ARKODE steps in ARK_ONE_STEP mode and the
// damping power v . D(u) v is integrated over every internal step by 3-point
// Gauss-Legendre on the dense output (ARKStepGetDky), clipped at t_out and
// the rest carried to the next call; y(t_out) then comes from ARK_NORMAL
// without a step, so steps and outputs are those of ARK_NORMAL.
#pragma once

#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/integrators/time_integrator.hpp>
#include <bbfem/linalg/linear_solver.hpp>

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace bbfem {

/// Settings of ArkodeIntegrator, validated by its constructor.
struct ArkodeOptions {
  double rtol = 1e-6;
  double atol = 1e-9;       // absolute tolerance of the displacements [m]
  /// As IdaOptions::atol_velocity (ARKStepSVtolerances).
  double atol_velocity = 0;
  /// The implicit Butcher table by its SUNDIALS name (a DIRK table).
  std::string table = "ARKODE_ESDIRK436L2SA_6_3_4";
  double max_step = 0;    // ARKStepSetMaxStep; 0: no limit
  double min_step = 0;    // ARKStepSetMinStep, the step floor; 0: none
  /// > 0: fixed steps of this size without error control (ARKStepSetFixedStep).
  double fixed_step = 0;
  /// As IdaOptions::max_steps (ARKStepSetMaxNumSteps set to what is left).
  long max_steps = 1000000;
  bool jacobian_every_step = false;
  /// Newton-matrix lagging (README, "Lagged Newton matrices"): a setup at
  /// least every lsetup_frequency steps (ARKStepSetLSetupFrequency; 0:
  /// SUNDIALS' 20) and when gamma has changed by more than delta_gamma_max
  /// relative to the factored one (ARKStepSetDeltaGammaMax; 0: SUNDIALS'
  /// 0.2). jacobian_every_step overrides the frequency.
  int lsetup_frequency = 0;
  double delta_gamma_max = 0;
  /// KLU's fill-reducing ordering: of the default condensed solver (when
  /// none is given and the automatic choice is KLU) and of SUNLinSol_KLU
  /// with full2n.
  KluOrdering ordering = KluOrdering::amd;
  /// As IdaOptions::max_inverted_elements.
  int max_inverted_elements = -1;
  /// false: Newton systems condensed to the n x n effective matrix and
  /// solved by the bbfem LinearSolver (default); true: SUNDIALS'
  /// SUNLinSol_KLU on the full 2n x 2n Jacobian (the reference).
  bool full2n = false;
};

/// The implicit (DIRK) Butcher tables of SUNDIALS 6.4 by name.
const std::vector<std::string>& arkode_implicit_tables();

/// ARKODE's ARKStep on the equations of motion (see the file comment).
/// options() returns the settings in use (atol_velocity resolved).
class ArkodeIntegrator final : public TimeIntegrator {
 public:
  /// The system must outlive the integrator (a temporary is refused).
  /// Newton systems are solved by `solver` (nullptr: the automatic choice
  /// of solver_choice.hpp, KLU with options.ordering when it picks KLU),
  /// which the integrator owns; unused with full2n.
  /// Throws InputError naming the option when options are invalid (an
  /// unknown table lists valid names).
  ArkodeIntegrator(MechanicalSystem& system, const ArkodeOptions& options,
                   std::unique_ptr<LinearSolver> solver = nullptr);
  ArkodeIntegrator(MechanicalSystem&& system, const ArkodeOptions& options,
                   std::unique_ptr<LinearSolver> solver = nullptr) = delete;
  ~ArkodeIntegrator() override;
  ArkodeIntegrator(const ArkodeIntegrator&) = delete;
  ArkodeIntegrator& operator=(const ArkodeIntegrator&) = delete;

  std::string method() const override { return "arkode"; }
  /// As IdaIntegrator::step_to, naming ARKStepEvolve.
  void step_to(State& state, double t_out) override;
  double dissipated() const override;
  IntegratorSummary summary() const override;
  /// The solver of the condensed effective matrix; null with full2n.
  const LinearSolver* linear_solver() const override;
  const ArkodeOptions& options() const;
  /// Order of the implicit method (the table's q).
  int order() const;

  /// Diagnostics through the code of the ARKODE callbacks (for tests): the
  /// right-hand side fi(t, y), dense copies of its Jacobian J, of the mass
  /// matrix diag(I, M) and of the Newton matrix M_big - gamma J, and,
  /// through the linear solver in use (condensed or full2n), the Newton
  /// matrix times x and the solution of (M_big - gamma J) x = b at y. They
  /// overwrite the tangent and factorization in use: not for use between
  /// step_to calls that should continue.
  Eigen::VectorXd rhs(double t, const Eigen::VectorXd& y);
  Eigen::MatrixXd jacobian(double t, const Eigen::VectorXd& y);
  Eigen::MatrixXd mass_matrix();
  Eigen::MatrixXd newton_matrix(double t, const Eigen::VectorXd& y, double gamma);
  Eigen::VectorXd newton_multiply(const Eigen::VectorXd& y, double gamma, const Eigen::VectorXd& x);
  Eigen::VectorXd newton_solve(const Eigen::VectorXd& y, double gamma, const Eigen::VectorXd& b);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bbfem
