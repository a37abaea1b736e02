#include <bbfem/integrators/details/step_matrix.hpp>

#include <bbfem/util/timer.hpp>

namespace bbfem::details {

void StepMatrix::begin(double alpha, double beta, double gamma, CorotationTangent tangent) {
  if (alpha != alpha_ || beta != beta_ || gamma != gamma_ || tangent != tangent_) factored_ = false;
  alpha_ = alpha;
  beta_ = beta;
  gamma_ = gamma;
  tangent_ = tangent;
}

void StepMatrix::setup(const Eigen::VectorXd& u, Eigen::VectorXd* f) {
  // A linear material's K never changes: A is factored once per coefficients.
  if (system_.is_linear() && factored_) {
    if (f) system_.internal_force(u, *f);
    return;
  }
  system_.internal_force_and_tangent(u, f ? *f : f_, K_, tangent_);
  system_.effective_matrix(alpha_, beta_, gamma_, K_, A_);
  factored_ = false;  // until factor() returns
  Timer t;
  solver_.factor(A_);
  seconds_factorization_ += t.seconds();
  ++setups_;
  factored_ = true;
}

void StepMatrix::solve(Eigen::VectorXd& rhs) {
  Timer t;
  solver_.solve(rhs);
  seconds_solve_ += t.seconds();
}

}  // namespace bbfem::details
