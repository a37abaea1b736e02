// Fixed-step implicit (backward) Euler for M a + D v + f(u) = f_ext:
//   v+ = v + h a,  u+ = u + h v+,
//   g(v+) = M (v+ - v) + h (D v+ + f(u + h v+) - f_ext) = 0,
// whose Newton matrix is the effective matrix M + h D + h^2 K(u+).
//
// `linearized` is the one-solve scheme of the source paper (its Eq. 2.111,
// after Baraff & Witkin 1998): with K = K(u) at the start of the step,
//   (M + h D + h^2 K) dv = h (f_ext - f(u) - D v) - h^2 K v.
// Its one solve is the step, so K must be positive semidefinite: with the
// exact Hessian of inverted elements M + h^2 K can be indefinite and the
// step unbounded (measured: shape errors of 1e26 and more), so the scheme
// takes the system's semidefinite_tangent() (for `exact` with the
// consistent force: warped for inverted elements, the Hessian clamped where
// it is indefinite, unchanged elsewhere). It is the first Newton iteration
// of `full` started from u+ = u wherever the element Hessians are
// semidefinite; `full` continues with the shared Newton solver
// (newton.hpp), refreshing the rotations and force at every iteration and
// the tangent at every iteration or, lagged (lag_ratio, the default), only
// when Newton slows down (within the step: each step starts with a fresh
// matrix), to its relative, absolute and update tests, with a line search on the incremental potential
//   Pi(w) = 1/2 (w - v).M (w - v) + h/2 w.D w + E(u + h w) - h f_ext.w,
// which is |x - x_pred|^2_M / (2 h^2) + |x - x_n|^2_D / (2 h) + E(x) -
// f_ext.x (up to a constant) for x = u + h w, x_pred = u + h v (Kane et al.
// 2000; Gast et al. 2015): g is its gradient, so a step is its minimiser.
//
// Time, step cutting and the step budget: see fixed_step.hpp. Full
// Newton's fallback at the step floor is the linearized step.
//
// Dissipation: the scheme's discrete energy balance charges the physical
// damping h v+ . D(u+) v+ per step (the right-endpoint rule the scheme
// itself applies), which dissipated() sums; backward Euler's numerical
// dissipation is not in it.
#pragma once

#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/integrators/fixed_step.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/linalg/newton.hpp>

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace bbfem {

struct ImplicitEulerOptions {
  double dt = 1e-3;            // > 0
  bool full_newton = false;    // false: the linearized one-solve scheme
  double tol = 1e-8;           // relative reduction of the Newton residual and update test (full)
  int max_iterations = 20;     // Newton iterations per step (full)
  StepControl control;         // step cutting, its fallback and the step budget
  double atol = 1e-15;         // absolute Newton test, relative to the residual's scale (full; newton.hpp)
  /// Lagged Newton matrix (full): NewtonOptions::lag_ratio, in [0, 1); 0:
  /// a matrix set up at every iteration.
  double lag_ratio = kNewtonLagRatio;
};

struct ImplicitEulerStats {
  long steps = 0;
  long newton_iterations = 0;  // failed attempts' included
  long linear_setups = 0;      // factorizations of the effective matrix
  long convergence_failures = 0;
  std::vector<int> iterations_per_step;
  /// Residual norms ||g_k|| of the last step's Newton iterations (k = 0 is
  /// the residual at the initial guess u+ = u).
  std::vector<double> last_residuals;
  double seconds_factorization = 0, seconds_solve = 0;
};

class ImplicitEuler final : public FixedStepIntegrator {
 public:
  /// The system must outlive the integrator (a temporary is refused);
  /// `solver` (nullptr: the automatic choice of solver_choice.hpp) is
  /// owned and analyses the model's pattern here. Throws InputError for
  /// invalid options.
  ImplicitEuler(MechanicalSystem& system, const ImplicitEulerOptions& options,
                std::unique_ptr<LinearSolver> solver = nullptr);
  ImplicitEuler(MechanicalSystem&& system, const ImplicitEulerOptions& options,
                std::unique_ptr<LinearSolver> solver = nullptr) = delete;
  ~ImplicitEuler() override;

  std::string method() const override { return "implicit-euler"; }
  double dissipated() const override { return dissipated_; }

  const ImplicitEulerStats& stats() const { return stats_; }
  const ImplicitEulerOptions& options() const { return options_; }
  const LinearSolver* linear_solver() const override { return solver_.get(); }
  /// ||M (v+ - v) / h + D(u+) v+ + f(u+) - f_ext|| of the last accepted
  /// step: the final Newton residual over h (full Newton), or how far the
  /// linearized step is from the backward Euler equations.
  double residual_norm() override;
  /// The corotational tangent of the Newton matrix: the system's for full
  /// Newton, its semidefinite_tangent() for the linearized scheme.
  CorotationTangent tangent() const;

 private:
  class StepProblem;
  void attempt_step(Eigen::VectorXd& u, Eigen::VectorXd& v, double h) override;
  /// Full Newton's last resort at the step floor: the linearized step.
  bool fallback_step(Eigen::VectorXd& u, Eigen::VectorXd& v, double h) override;
  // One step, by full Newton or (linearized) its first iteration with the
  // semidefinite tangent.
  void take_step(Eigen::VectorXd& u, Eigen::VectorXd& v, double h, bool linearized);
  void start(const State& state) override;
  void method_summary(IntegratorSummary& summary) const override;

  MechanicalSystem& system_;
  ImplicitEulerOptions options_;
  std::unique_ptr<LinearSolver> solver_;
  std::unique_ptr<StepProblem> problem_;
  ImplicitEulerStats stats_;
  double dissipated_ = 0;
  struct {
    Eigen::VectorXd u, v, v_start;  // u+, v+ and the step's initial v
    double h = 0;                   // 0: no step yet
    double t = 0;                   // its end time t_{n+1}
  } last_step_;
};

}  // namespace bbfem
