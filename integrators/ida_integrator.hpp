// IDA (SUNDIALS: variable-order, variable-step BDF in fixed-leading-
// coefficient form) on the equations of motion written as an implicit DAE
// in y = [u; v] over the free DOFs:
//   F(t, y, y') = [ u' - v                        ]  = 0.
//                 [ M v' + D v + f(u) - f_ext(t)  ]
// Newton matrix (IDA's J = dF/dy + cj dF/dy'):
//   [ cj I      -I        ]
//   [ K(u)   cj M + D     ]
// solved by default through the condensed seam (details/condensed_newton):
// row 1 gives dv = cj du - r1, and du solves the n x n effective matrix
// (cj^2 M + cj D + K) du = r2 + (cj M + D) r1 of DESIGN.md with the bbfem
// LinearSolver, factored when IDA sets up (SUNDIALS keeps its own lagging
// and scaling: a matrix-based custom SUNLinearSolver). full2n = true solves
// the 2n x 2n matrix, in a CSC pattern built once, with SUNLinSol_KLU
// instead: the reference the condensed route is tested against.
//
// max_order defaults to 2: BDF of order 3-5 is not A-stable, and the
// undamped elastic modes have their eigenvalues +-i omega on the imaginary
// axis, part of which lies outside the stability regions of BDF3-5. IDA
// resolves only the low modes; an unresolved stiff mode whose h omega falls
// in such a band would grow, so orders above 2 are only for damped scenes.
//
// Error control: IDASVtolerances, atol on u and atol_velocity on v (by
// default atol times a frequency of the mesh: velocity_tolerance.hpp);
// max_steps bounds the steps of the integrator's whole life and min_step is
// IDASetMinStep, a floor at which a failing step ends the run.
//
// Each residual evaluation computes f(u) afresh, so the corotational
// rotations are refreshed at every Newton iteration; the Jacobian callback
// evaluates the tangent K(u). IDA reuses a factored Newton matrix while
// cj / cj_built stays in (0.6, 1.67) (IDASetDeltaCjLSetup's default 0.25)
// and Newton converges; IDA 6.4 has no "every n steps" setting, so
// jacobian_every_step forces a fresh Jacobian at every nonlinear solve by
// wrapping the Newton solver (SUNNonlinSol_Newton with callLSetup always on).
//
// Output times: IDASolve in IDA_NORMAL mode steps past t_out and returns
// y(t_out) from IDA's interpolating polynomial, so the output times never
// change the step-size sequence.
//
// State: step_to integrates from the state it is given. The first call
// initialises IDA (IDAInit) with the consistent y'(t0) = [v0; a0],
// M a0 = f_ext - f(u0) - D v0 (M factored once by a KLU of the adapter's
// own); passing back the state the last call returned continues with IDA's
// history and step size; any other state re-initialises (IDAReInit, counted
// in summary().restarts). Counters stay cumulative over restarts.
//
// Dissipation (only with damping): IDA steps in IDA_ONE_STEP mode and the
// damping power v . D(u) v is integrated over every internal step by 3-point
// Gauss-Legendre on IDA's interpolating polynomial (IDAGetDky), clipped at
// t_out and the rest carried to the next call; y(t_out) then comes from
// IDA_NORMAL without a step, so steps and outputs are those of IDA_NORMAL.
#pragma once

#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/integrators/time_integrator.hpp>
#include <bbfem/linalg/linear_solver.hpp>

#include <Eigen/Core>

#include <memory>
#include <string>

namespace bbfem {

/// Settings of IdaIntegrator, validated by its constructor.
struct IdaOptions {
  double rtol = 1e-6;
  double atol = 1e-9;                 // absolute tolerance of the displacements [m]
  /// Absolute tolerance of the velocities [m/s] (IDASVtolerances); 0:
  /// default_atol_velocity(model, atol) (velocity_tolerance.hpp).
  double atol_velocity = 0;
  int max_order = 2;                  // 1..5, see the header comment
  double max_step = 0;                // IDASetMaxStep; 0: no limit
  double min_step = 0;                // IDASetMinStep, the step floor; 0: none
  double init_step = 0;               // IDASetInitStep; 0: IDA's estimate
  /// The step budget of the integrator's whole life, over every step_to
  /// call and restart (IDASetMaxNumSteps is set to what is left before each
  /// IDASolve); spent, it ends step_to with an IntegrationError.
  long max_steps = 1000000;
  /// false: SUNDIALS' policy (a new Jacobian when cj leaves (0.6, 1.67) times
  /// its value at the last one, or Newton fails to converge); true: a new
  /// Jacobian at every nonlinear solve.
  bool jacobian_every_step = false;
  /// A new Newton matrix when cj has changed by more than this relative to
  /// the factored one (IDASetDeltaCjLSetup; 0: SUNDIALS' 0.25). README,
  /// "Lagged Newton matrices".
  double delta_cj_lsetup = 0;
  /// KLU's fill-reducing ordering: of the default condensed solver (when
  /// none is given and the automatic choice is KLU), of IDA's mass solve
  /// with full2n, and of SUNLinSol_KLU with full2n.
  KluOrdering ordering = KluOrdering::amd;  // measured faster than COLAMD here
  /// Residual evaluations at states with more inverted elements than this
  /// ask IDA for a smaller step; -1: no limit (inversion recovery handles
  /// them).
  int max_inverted_elements = -1;
  /// false: Newton systems condensed to the n x n effective matrix and
  /// solved by the bbfem LinearSolver (default); true: SUNDIALS'
  /// SUNLinSol_KLU on the full 2n x 2n Jacobian (the reference).
  bool full2n = false;
};

/// IDA on the equations of motion (see the file comment). options()
/// returns the settings in use (atol_velocity resolved).
class IdaIntegrator final : public TimeIntegrator {
 public:
  /// The system must outlive the integrator (a temporary is refused).
  /// Newton systems are solved by `solver` (nullptr: the automatic choice
  /// of solver_choice.hpp, KLU with options.ordering when it picks KLU),
  /// which the integrator owns; unused with full2n.
  /// Throws InputError naming the option when options are invalid.
  IdaIntegrator(MechanicalSystem& system, const IdaOptions& options, std::unique_ptr<LinearSolver> solver = nullptr);
  IdaIntegrator(MechanicalSystem&& system, const IdaOptions& options,
                std::unique_ptr<LinearSolver> solver = nullptr) = delete;
  ~IdaIntegrator() override;
  IdaIntegrator(const IdaIntegrator&) = delete;
  IdaIntegrator& operator=(const IdaIntegrator&) = delete;

  std::string method() const override { return "ida"; }
  /// Throws IntegrationError naming IDASolve, its flag and the counters when
  /// IDA fails; an exception thrown inside a callback is rethrown as it was.
  void step_to(State& state, double t_out) override;
  double dissipated() const override;
  IntegratorSummary summary() const override;
  /// The solver of the condensed effective matrix; null with full2n.
  const LinearSolver* linear_solver() const override;
  const IdaOptions& options() const;
  /// The force part of F(t_n, y_n, y'_n) at IDA's current time t_n (the
  /// last accepted step), y and y' from its history (IDAGetDky).
  double residual_norm() override;

  /// Diagnostics through the code of the IDA callbacks (for tests): the
  /// residual F(t, y, y'), a dense copy of the Newton matrix
  /// J = dF/dy + cj dF/dy' at y, and, through the linear solver in use
  /// (condensed or full2n), J x and the solution of J x = b at y and cj.
  /// They overwrite the tangent and factorization in use: not for use
  /// between step_to calls that should continue.
  Eigen::VectorXd residual(double t, const Eigen::VectorXd& y, const Eigen::VectorXd& yp);
  Eigen::MatrixXd newton_matrix(double t, const Eigen::VectorXd& y, double cj);
  Eigen::VectorXd newton_multiply(const Eigen::VectorXd& y, double cj, const Eigen::VectorXd& x);
  Eigen::VectorXd newton_solve(const Eigen::VectorXd& y, double cj, const Eigen::VectorXd& b);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bbfem
