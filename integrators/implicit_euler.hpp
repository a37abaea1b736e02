// Fixed-step implicit (backward) Euler for M a + D v + f(u) = f_ext:
//   v+ = v + h a,  u+ = u + h v+,
//   g(v+) = M (v+ - v) + h (D v+ + f(u + h v+) - f_ext) = 0,
// whose Newton matrix is the effective matrix M + h D + h^2 K(u+).
//
// `linearized` is the one-solve scheme of the source paper (its Eq. 2.111,
// after Baraff & Witkin 1998): with K = K(u) at the start of the step,
//   (M + h D + h^2 K) dv = h (f_ext - f(u) - D v) - h^2 K v.
// It is exactly the first Newton iteration of `full` started from u+ = u,
// which `full` then continues, refreshing the rotations, force and tangent
// at every iteration, until ||g|| <= tol ||g_0||, with a backtracking line
// search on ||g||.
#pragma once

#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/fem/mechanical_system.hpp>

#include <Eigen/Core>

#include <vector>

namespace bbfem {

struct ImplicitEulerOptions {
  double dt = 1e-3;
  bool full_newton = false;
  double tol = 1e-8;           // relative reduction of the Newton residual
  int max_iterations = 20;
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

class ImplicitEuler {
 public:
  /// The system and solver must outlive the integrator. The solver analyses
  /// the model's pattern once here.
  ImplicitEuler(MechanicalSystem& system, LinearSolver& solver, const ImplicitEulerOptions& options);

  /// Advances (u, v) by one step of size options.dt. Throws
  /// std::runtime_error when full Newton does not converge, or the state
  /// stops being finite.
  void step(Eigen::VectorXd& u, Eigen::VectorXd& v);

  const ImplicitEulerStats& stats() const { return stats_; }
  const ImplicitEulerOptions& options() const { return options_; }

 private:
  void factor_effective_matrix(const Eigen::VectorXd& u);
  void residual(const Eigen::VectorXd& u_new, const Eigen::VectorXd& v, const Eigen::VectorXd& w, Eigen::VectorXd& g);

  static constexpr int kMaxHalvings = 6;

  MechanicalSystem& system_;
  LinearSolver& solver_;
  ImplicitEulerOptions options_;
  ImplicitEulerStats stats_;
  CscMatrix K_, A_;
  Eigen::VectorXd f_, g_, dv_, work_, work2_;
  bool factored_once_ = false;
};

}  // namespace bbfem
