// IDA (SUNDIALS: variable-order, variable-step BDF in fixed-leading-
// coefficient form) on the equations of motion written as an implicit DAE
// in y = [u; v] over the free DOFs:
//   F(t, y, y') = [ u' - v                        ]  = 0.
//                 [ M v' + D v + f(u) - f_ext(t)  ]
// Newton matrix (IDA's J = dF/dy + cj dF/dy'), a 2n x 2n CSC matrix on a
// pattern built once from the model pattern and solved by SUNLinSol_KLU:
//   [ cj I      -I        ]
//   [ K(u)   cj M + D     ]
// (eliminating du gives the n x n effective matrix cj^2 M + cj D + K of
// DESIGN.md; the condensed route is a possible replacement of the linear
// solver, invisible outside this adapter).
//
// max_order defaults to 2: BDF of order 3-5 is not A-stable, and the
// undamped elastic modes have their eigenvalues +-i omega on the imaginary
// axis, part of which lies outside the stability regions of BDF3-5. IDA
// resolves only the low modes; an unresolved stiff mode whose h omega falls
// in such a band would grow, so orders above 2 are only for damped scenes.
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
// Dissipation (only with damping): IDA steps in IDA_ONE_STEP mode and the
// damping power v . D(u) v is integrated over every internal step by 3-point
// Gauss-Legendre on IDA's interpolating polynomial (IDAGetDky), clipped at
// t_out and the rest carried to the next call; y(t_out) then comes from
// IDA_NORMAL without a step, so steps and outputs are those of IDA_NORMAL.
#pragma once

#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/scene/scene.hpp>
#include <bbfem/integrators/stepper.hpp>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <memory>
#include <string>

namespace bbfem {

struct IdaOptions {
  double rtol = 1e-6;
  double atol = 1e-9;
  int max_order = 2;                  // 1..5, see the header comment
  double max_step = 0;                // IDASetMaxStep; 0: no limit
  double init_step = 0;               // IDASetInitStep; 0: IDA's estimate
  long max_steps = 100000;            // IDASetMaxNumSteps, per advance_to call
  /// false: SUNDIALS' policy (a new Jacobian when cj leaves (0.6, 1.67) times
  /// its value at the last one, or Newton fails to converge); true: a new
  /// Jacobian at every nonlinear solve.
  bool jacobian_every_step = false;
  KluOrdering ordering = KluOrdering::amd;  // measured faster than COLAMD here
  /// Residual evaluations at states with more inverted elements than this
  /// ask IDA for a smaller step; -1: no limit (inversion recovery handles
  /// them).
  int max_inverted_elements = -1;
};

/// The scene's settings: rtol, atol, max_order, max_step.
IdaOptions ida_options(const IntegratorSpec& spec);

class IdaStepper final : public Stepper {
 public:
  /// Starts at t = 0 from (u0, v0) with the consistent y'(0) = [v0; a0],
  /// M a0 = f_ext - f(u0) - D v0 solved with `solver` (which this call
  /// analyses and factors). The system must outlive the stepper. Throws
  /// std::invalid_argument for invalid options.
  IdaStepper(MechanicalSystem& system, LinearSolver& solver, const IdaOptions& options,
             const Eigen::VectorXd& u0, const Eigen::VectorXd& v0);
  ~IdaStepper() override;
  IdaStepper(const IdaStepper&) = delete;
  IdaStepper& operator=(const IdaStepper&) = delete;

  std::string method() const override { return "ida"; }
  /// (u, v) are outputs: IDA keeps the state between calls. Throws
  /// std::runtime_error naming IDASolve, its flag and the counters when IDA
  /// fails; an exception thrown inside a callback is rethrown as it was.
  void advance_to(double t_out, Eigen::VectorXd& u, Eigen::VectorXd& v) override;
  double time() const override;
  double dissipated() const override;
  StepperStatus status() const override;
  nlohmann::json settings() const override;

  /// Diagnostics through the code of the IDA callbacks (for tests): the
  /// residual F(t, y, y') and a dense copy of the Newton matrix
  /// dF/dy + cj dF/dy' at y.
  Eigen::VectorXd residual(double t, const Eigen::VectorXd& y, const Eigen::VectorXd& yp);
  Eigen::MatrixXd newton_matrix(double t, const Eigen::VectorXd& y, double cj);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bbfem
