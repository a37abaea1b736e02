// Fixed-step implicit (backward) Euler for M a + D v + f(u) = f_ext:
//   v+ = v + h a,  u+ = u + h v+,
//   g(v+) = M (v+ - v) + h (D v+ + f(u + h v+) - f_ext) = 0,
// whose Newton matrix is the effective matrix M + h D + h^2 K(u+).
//
// `linearized` is the one-solve scheme of the source paper (its Eq. 2.111,
// after Baraff & Witkin 1998): with K = K(u) at the start of the step,
//   (M + h D + h^2 K) dv = h (f_ext - f(u) - D v) - h^2 K v.
// It is exactly the first Newton iteration of `full` started from u+ = u,
// which `full` then continues with the shared Newton solver (newton.hpp),
// refreshing the rotations, force and tangent at every iteration, until
// ||g|| <= tol ||g_0||, with a backtracking line search on ||g||.
//
// Time, step cutting and the step budget: see fixed_step.hpp.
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
  double tol = 1e-8;           // relative reduction of the Newton residual (full)
  int max_iterations = 20;     // Newton iterations per step (full)
  StepControl control;         // step cutting and the step budget
};

struct ImplicitEulerStats {
  long steps = 0;
  long newton_iterations = 0;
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
  /// `solver` (nullptr: KLU) is owned and analyses the model's pattern
  /// here. Throws InputError for invalid options.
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

 private:
  class StepProblem;
  void attempt_step(Eigen::VectorXd& u, Eigen::VectorXd& v, double h) override;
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
  } last_step_;
};

}  // namespace bbfem
