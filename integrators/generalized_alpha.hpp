// Fixed-step generalized-alpha (Chung & Hulbert 1993, J. Appl. Mech.
// 60:371) for M a + D v + f(u) = f_ext: second order, unconditionally
// stable for linear problems, with high-frequency dissipation set by one
// number, the spectral radius rho_inf in [0, 1] of the step's amplification
// as omega h -> infinity (1: none; 0: the high modes are annihilated in one
// step), and the least low-frequency dissipation for that rho_inf.
//
// The step from (u_n, v_n, a_n) to t_{n+1} = t_n + h: Newmark's update,
//   u_{n+1} = u_n + h v_n + h^2 ((1/2 - beta) a_n + beta a_{n+1}),
//   v_{n+1} = v_n + h ((1 - gamma) a_n + gamma a_{n+1}),
// and Chung & Hulbert's balance at intermediate points (with
// x_{n+1-alpha} = (1 - alpha) x_{n+1} + alpha x_n),
//   M a_{n+1-alpha_m} + D(u_{n+1-alpha_f}) v_{n+1-alpha_f}
//       + f(u_{n+1-alpha_f}) - f_ext = 0,
// with their parameters from rho_inf (gamma for second order, beta and
// alpha_m, alpha_f for the most high- and the least low-frequency
// dissipation):
//   alpha_m = (2 rho_inf - 1) / (rho_inf + 1), alpha_f = rho_inf / (rho_inf + 1),
//   gamma = 1/2 - alpha_m + alpha_f, beta = (1 - alpha_m + alpha_f)^2 / 4.
//
// The nonlinear force is evaluated at u_{n+1-alpha_f} (the generalized
// midpoint form), not interpolated between f(u_n) and f(u_{n+1}) (the
// trapezoidal form; for a linear force both are Chung & Hulbert's). Why: with
// rho_inf = 1 (alpha_m = alpha_f = gamma = 1/2, beta = 1/4) the midpoint
// form is exactly the implicit midpoint rule on (u, v), which is symplectic
// and keeps every quadratic invariant, so the linear and angular momentum
// of the consistent corotational force are conserved to Newton's
// tolerance, and the energy of a linear system exactly, while the
// trapezoidal form (the trapezoidal rule at rho_inf = 1) does not conserve
// the angular momentum of a rotating body: its change per step carries
// the torque (x_n + x_{n+1})/2 x (f(u_n) + f(u_{n+1})), which does not
// vanish although each x_k x f(u_k) does (Simo & Tarnow 1992, ZAMP 43:757,
// discuss both rules). Both forms are second order and agree for a linear
// force.
//
// Newton (the shared solver, newton.hpp) on x = a_{n+1}, from the x for
// which u_{n+1} = u_n (so that the first iteration linearizes about the
// start of the step, as implicit Euler's does; the constant-acceleration
// start a_{n+1} = a_n took 12 % fewer iterations on the shipped falling
// cantilever, the same on the spinning bar and 8 % more on the inverted
// cube, measured with the default rho_inf), with the rotations and force
// refreshed at every iteration and the tangent at every iteration or,
// lagged (lag_ratio, the default), when Newton slows down, as implicit
// Euler's. u_{n+1}, v_{n+1} and the
// intermediate points are affine in x (d u_mid/dx = (1 - alpha_f) beta h^2,
// d v_mid/dx = (1 - alpha_f) gamma h, d a_mid/dx = 1 - alpha_m), so the
// Newton matrix is the effective matrix
//   (1 - alpha_m) M + (1 - alpha_f) gamma h D + (1 - alpha_f) beta h^2 K(u_mid)
// (scaled like implicit Euler's M + h D + h^2 K; a linear material's is
// factored once per step size). When f is the
// gradient of the elastic energy E and D is constant, the residual is the
// gradient of the incremental potential
//   Pi(x) = a_mid.M a_mid / (2 (1 - alpha_m))
//         + v_mid.D v_mid / (2 (1 - alpha_f) gamma h)
//         + E(u_mid) / ((1 - alpha_f) beta h^2) - f_ext.x,
// the line search's merit function (mid: the balance's points).
//
// The start: a_0 = M^{-1} (f_ext - f(u_0) - D v_0), through a solver of the
// mass matrix of its own, whenever step_to starts afresh. The acceleration
// is the method's private state (a checkpoint keeps it for a bitwise
// continuation; step cutting restores it with u and v).
//
// Dissipation: per step, h v_{n+1-alpha_f}.D(u_{n+1-alpha_f}) v_{n+1-alpha_f},
// the damping force the balance applies times the velocity at the same
// point (a midpoint rule, second order). With rho_inf = 1 and a linear
// system it is exactly the energy the scheme takes out, so energy.csv's
// total is then conserved to round-off; the numerical dissipation of
// rho_inf < 1 is not in it.
//
// The price: full Newton always (at least two force evaluations per step,
// where linearized implicit Euler takes one), a third state vector, and at
// rho_inf = 1 no damping of the mesh modes a sudden load excites; a
// nonlinear material's energy is not conserved exactly at any rho_inf.
// test_generalized_alpha measures the order (linear mode against its closed
// form, corotational bar against a fine run), the spectral radius at low
// and high omega h, energy and momenta at rho_inf = 1, and the interface.
//
// Time, step cutting and the step budget: see fixed_step.hpp.
#pragma once

#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/integrators/fixed_step.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/linalg/newton.hpp>

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace bbfem {

struct GeneralizedAlphaOptions {
  double dt = 1e-3;           // > 0
  /// Spectral radius at infinite frequency, in [0, 1]. The default 0.9
  /// damps the modes far above 1/h (which a mesh does not resolve in
  /// space anyway) by about 0.9 per step, while a mode with 20 steps per
  /// period loses 1.5e-5 of its amplitude per period (1.4e-8 at 200).
  double rho_inf = 0.9;
  double tol = 1e-8;          // relative reduction of the Newton residual
  int max_iterations = 20;    // Newton iterations per step
  StepControl control;        // step cutting and the step budget
  /// Lagged Newton matrix: NewtonOptions::lag_ratio, in [0, 1); 0: a
  /// matrix set up at every iteration.
  double lag_ratio = kNewtonLagRatio;
};

/// The scheme's coefficients from rho_inf (Chung & Hulbert 1993).
struct GeneralizedAlphaParameters {
  double alpha_m = 0.5, alpha_f = 0.5, gamma = 0.5, beta = 0.25;
  /// Throws InputError unless rho_inf is in [0, 1].
  static GeneralizedAlphaParameters from_rho_inf(double rho_inf);
};

struct GeneralizedAlphaStats {
  long steps = 0;
  long newton_iterations = 0;
  long linear_setups = 0;      // factorizations of the effective matrix
  long convergence_failures = 0;
  int last_iterations = 0;     // Newton iterations of the last step
  /// Residual norms of the last step's Newton iterations (k = 0 at d = 0).
  std::vector<double> last_residuals;
  double seconds_factorization = 0, seconds_solve = 0;
};

class GeneralizedAlpha final : public FixedStepIntegrator {
 public:
  /// The system must outlive the integrator (a temporary is refused);
  /// `solver` (nullptr: the automatic choice of solver_choice.hpp) is
  /// owned and analyses the model's pattern here; the mass matrix gets
  /// solver->another(). Throws InputError for invalid options.
  GeneralizedAlpha(MechanicalSystem& system, const GeneralizedAlphaOptions& options,
                   std::unique_ptr<LinearSolver> solver = nullptr);
  GeneralizedAlpha(MechanicalSystem&& system, const GeneralizedAlphaOptions& options,
                   std::unique_ptr<LinearSolver> solver = nullptr) = delete;
  ~GeneralizedAlpha() override;

  std::string method() const override { return "generalized-alpha"; }
  double dissipated() const override { return dissipated_; }
  /// The acceleration a_n of the current state.
  Eigen::VectorXd private_state() const override { return a_; }

  const GeneralizedAlphaParameters& parameters() const { return parameters_; }
  const GeneralizedAlphaStats& stats() const { return stats_; }
  const GeneralizedAlphaOptions& options() const { return options_; }
  const LinearSolver* linear_solver() const override { return solver_.get(); }
  /// ||M a_{n+1-alpha_m} + D v_{n+1-alpha_f} + f(u_{n+1-alpha_f}) - f_ext||
  /// of the last accepted step: the balance the scheme solves (at its
  /// intermediate points; at t_{n+1} itself the equations of motion hold
  /// only to the scheme's accuracy), i.e. Newton's final residual.
  double residual_norm() override;

 private:
  class StepProblem;
  void attempt_step(Eigen::VectorXd& u, Eigen::VectorXd& v, double h) override;
  void start(const State& state) override;
  void set_private_state(const Eigen::VectorXd& a) override;
  void method_summary(IntegratorSummary& summary) const override;

  MechanicalSystem& system_;
  GeneralizedAlphaOptions options_;
  GeneralizedAlphaParameters parameters_;
  std::unique_ptr<LinearSolver> solver_;
  std::unique_ptr<LinearSolver> mass_solver_;  // factored at the first start
  std::unique_ptr<StepProblem> problem_;
  GeneralizedAlphaStats stats_;
  Eigen::VectorXd a_;  // acceleration at the current state
  // The last accepted step's balance points (empty before the first step).
  Eigen::VectorXd last_u_mid_, last_v_mid_, last_a_mid_;
  double last_t_mid_ = 0;
  double dissipated_ = 0;
};

}  // namespace bbfem
