// The Newton matrix of a fixed-step scheme (implicit Euler, generalized-
// alpha): the effective matrix A = alpha M + beta D + gamma K(u) of one step
// size, assembled and factored through the scheme's LinearSolver, timed and
// counted in the scheme's stats.
//
// A linear material's K never changes, so A is assembled and factored once
// per set of coefficients (per step size): later setups evaluate the force
// alone. forget() drops the factor after a failed attempt, so a retry
// always starts from a fresh matrix.
//
// A lagged Newton matrix (NewtonOptions::lag_ratio) lags within a step
// only: every step of a nonlinear material starts with a setup at its
// start, so a step's result depends on the state it starts from alone
// (bitwise: output times and a checkpoint's continuation do not change
// it, as fixed_step.hpp and GeneralizedAlpha::private_state promise).
#pragma once

#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/linalg/sparse_matrix.hpp>

#include <Eigen/Core>

namespace bbfem::details {

class StepMatrix {
 public:
  /// The counters are the scheme's (its stats' fields); everything given
  /// must outlive this.
  StepMatrix(MechanicalSystem& system, LinearSolver& solver, long& setups, double& seconds_factorization,
             double& seconds_solve)
      : system_(system),
        solver_(solver),
        setups_(setups),
        seconds_factorization_(seconds_factorization),
        seconds_solve_(seconds_solve) {}

  /// The coefficients of A and the corotational tangent of K for the
  /// coming setups; a change forgets the factored matrix.
  void begin(double alpha, double beta, double gamma, CorotationTangent tangent);
  /// A at u assembled and factored, and f(u) into *f (unless f is null),
  /// except when the material is linear and A is factored for these
  /// coefficients already: then f(u) alone (and nothing when f is null).
  void setup(const Eigen::VectorXd& u, Eigen::VectorXd* f);
  /// Whether A is factored for the current coefficients and tangent.
  bool factored() const { return factored_; }
  /// Whether a lagged Newton may keep A after the latest force evaluation:
  /// not when it had elements at or below the inversion threshold (the SVD
  /// path: inverted or nearly so), whose tangent changes abruptly; lagging
  /// there sent the mirrored and half-inverted cubes off (shape errors of
  /// 1e12 and more, where a matrix at every iteration recovers them).
  bool may_lag() const { return system_.counters().last_svd_fallbacks == 0; }
  /// Drops the factored matrix: the next setup factors.
  void forget() { factored_ = false; }
  /// rhs = A^{-1} rhs with the factored A, timed.
  void solve(Eigen::VectorXd& rhs);

 private:
  MechanicalSystem& system_;
  LinearSolver& solver_;
  long& setups_;
  double& seconds_factorization_;
  double& seconds_solve_;
  double alpha_ = 0, beta_ = 0, gamma_ = 0;
  CorotationTangent tangent_ = CorotationTangent::exact;
  bool factored_ = false;
  CscMatrix K_, A_;
  Eigen::VectorXd f_;  // the force when the caller does not want it
};

}  // namespace bbfem::details
