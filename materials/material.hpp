// The material interface: per element, given the current control-point
// positions and the element's rest data, the internal force and optionally
// its tangent (3x3 node blocks), and for output the Cauchy stress and a
// strain at a point of the element. Materials never see global indices.
#pragma once

#include <bbfem/materials/corotation.hpp>
#include <bbfem/materials/element_quadrature.hpp>

#include <Eigen/Core>
#include <Eigen/LU>

#include <vector>

namespace bbfem {

/// What a material needs of an element at rest.
template <int N>
struct ElementRest {
  /// Quadrature points of the materials that integrate a stress (the
  /// neo-Hookean one); empty for the others.
  std::vector<QuadraturePoint<N>> quadrature;

  NodeMatrix<N> K0;                          // linear-elastic stiffness
  NodeVector<N> X;                           // rest control-point positions
  Eigen::Matrix<double, 4, 3> grad_lambda;   // rest barycentric gradients
  double lambda = 0, mu = 0;                 // Lamé parameters of the element (from its young/poisson)
};

/// Cauchy stress and a spatial strain tensor at the point of barycentric
/// coordinates b of the element at control-point positions x.
struct StressStrain { Eigen::Matrix3d cauchy = Eigen::Matrix3d::Zero(), strain = Eigen::Matrix3d::Zero(); };

/// dx/dX of the BB field of the control-point positions x at barycentric
/// coordinates b (N = 4: the constant corner gradient; N = 10: local nodes
/// in BB order, corners then edges 01, 02, 03, 12, 13, 23). With
/// g_c = grad(lambda_c) (rest), B_c = lambda_c^2 and B_ab = 2 lambda_a lambda_b:
///   grad B_c = 2 lambda_c g_c,  grad B_ab = 2 (lambda_a g_b + lambda_b g_a).
template <int N>
Eigen::Matrix3d field_gradient(const NodeVector<N>& x, const Eigen::Matrix<double, 4, 3>& grad_lambda,
                               const Eigen::Vector4d& b) {
  static_assert(N == 4 || N == 10, "linear or quadratic tetrahedra");
  if constexpr (N == 4) {
    return corner_deformation_gradient(corner_positions<N>(x), grad_lambda);
  } else {
    constexpr int kEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
    Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
    for (int c = 0; c < 4; ++c)
      F.noalias() += x.template segment<3>(3 * c) * (2 * b[c] * grad_lambda.row(c));
    for (int k = 0; k < 6; ++k) {
      const int a = kEdges[k][0], c = kEdges[k][1];
      F.noalias() += x.template segment<3>(3 * (4 + k)) *
                     (2 * (b[a] * grad_lambda.row(c) + b[c] * grad_lambda.row(a)));
    }
    return F;
  }
}

/// Hooke's law sigma = lambda tr(eps) I + 2 mu eps.
inline Eigen::Matrix3d isotropic_stress(double lambda, double mu, const Eigen::Matrix3d& eps) {
  return lambda * eps.trace() * Eigen::Matrix3d::Identity() + 2 * mu * eps;
}

struct MaterialEvaluation {
  double det_F = 1;               // of the corner (linear) part of the deformation
  bool used_svd = false;          // inversion-safe rotation was needed
  bool rotation_singular = false; // R not differentiable: paper force and warped tangent used
  /// The force is not defined at x (a hyperelastic element with J <= 0 at
  /// a quadrature point): f and K are NaN, the caller must not use them.
  bool undefined = false;
};

template <int N>
class Material {
 public:
  virtual ~Material() = default;
  /// Internal force f (M a + f = f_ext) at positions x; tangent K = df/dx
  /// when K is not null.
  virtual MaterialEvaluation force(const ElementRest<N>& rest, const NodeVector<N>& x,
                                   NodeVector<N>& f, NodeMatrix<N>* K) const = 0;
  /// Stored elastic energy at positions x.
  virtual double energy(const ElementRest<N>& rest, const NodeVector<N>& x) const = 0;
  /// The stiffness that Rayleigh stiffness damping uses at positions x:
  /// D_e = beta * Kd with Kd v = 0 for every rigid velocity v (the rest K0
  /// for the linear material, the corotated J^T K0 J otherwise).
  virtual MaterialEvaluation damping_stiffness(const ElementRest<N>& rest, const NodeVector<N>& x,
                                               NodeMatrix<N>& Kd) const = 0;
  /// Whether the force depends on a per-element rotation (so callers count
  /// rotation updates only for the material that has them).
  virtual bool rotates() const = 0;
  /// Cauchy stress and a spatial strain tensor at the point of barycentric
  /// coordinates b of the element at control-point positions x.
  virtual StressStrain stress_strain(const ElementRest<N>& rest, const NodeVector<N>& x,
                                     const Eigen::Vector4d& b) const = 0;
};

/// Small-strain linear elasticity: f = K0 (x - X), K = K0.
template <int N>
class LinearMaterial final : public Material<N> {
 public:
  MaterialEvaluation force(const ElementRest<N>& rest, const NodeVector<N>& x, NodeVector<N>& f,
                           NodeMatrix<N>* K) const override {
    f.noalias() = rest.K0 * (x - rest.X);
    if (K) *K = rest.K0;
    MaterialEvaluation e;
    e.det_F = corner_deformation_gradient(corner_positions<N>(x), rest.grad_lambda).determinant();
    return e;
  }
  double energy(const ElementRest<N>& rest, const NodeVector<N>& x) const override {
    const NodeVector<N> d = x - rest.X;
    return 0.5 * d.dot(rest.K0 * d);
  }
  MaterialEvaluation damping_stiffness(const ElementRest<N>& rest, const NodeVector<N>&,
                                       NodeMatrix<N>& Kd) const override {
    Kd = rest.K0;
    return {};
  }
  bool rotates() const override { return false; }
  /// The small strain eps = sym(grad u), u = x - X, and Hooke's stress.
  StressStrain stress_strain(const ElementRest<N>& rest, const NodeVector<N>& x,
                             const Eigen::Vector4d& b) const override {
    const Eigen::Matrix3d H = field_gradient<N>(x - rest.X, rest.grad_lambda, b);
    StressStrain s;
    s.strain = 0.5 * (H + H.transpose());
    s.cauchy = isotropic_stress(rest.lambda, rest.mu, s.strain);
    return s;
  }
};

/// Corotational linear elasticity with inversion recovery (corotation.hpp).
template <int N>
class CorotationalMaterial final : public Material<N> {
 public:
  explicit CorotationalMaterial(const CorotationOptions& options) : options_(options) {}
  MaterialEvaluation force(const ElementRest<N>& rest, const NodeVector<N>& x, NodeVector<N>& f,
                           NodeMatrix<N>* K) const override {
    const CorotationInfo info = corotational_force<N>(rest.K0, rest.X, x, rest.grad_lambda, options_, f, K);
    return {info.det_F, info.used_svd, info.rotation_singular};
  }
  MaterialEvaluation damping_stiffness(const ElementRest<N>& rest, const NodeVector<N>& x,
                                       NodeMatrix<N>& Kd) const override {
    const CorotationInfo info = corotated_stiffness<N>(rest.K0, rest.X, x, rest.grad_lambda, options_, Kd);
    return {info.det_F, info.used_svd, info.rotation_singular};
  }
  double energy(const ElementRest<N>& rest, const NodeVector<N>& x) const override {
    return corotational_energy<N>(rest.K0, rest.X, x, rest.grad_lambda, options_.inversion_threshold);
  }
  bool rotates() const override { return true; }
  /// In the element's rotated frame (R of the corner deformation, as the
  /// force) the small strain of the corotated displacement gradient,
  /// eps_c = sym(R^T F - I), F = dx/dX at b, and Hooke's sigma_c; rotated
  /// back: sigma = R sigma_c R^T, strain R eps_c R^T (Müller & Gross 2004:
  /// the corotated linear stress, objective under rigid rotations).
  StressStrain stress_strain(const ElementRest<N>& rest, const NodeVector<N>& x,
                             const Eigen::Vector4d& b) const override {
    const Eigen::Matrix3d R =
        rotation_of(corner_deformation_gradient(corner_positions<N>(x), rest.grad_lambda), options_.inversion_threshold).R;
    const Eigen::Matrix3d H = R.transpose() * field_gradient<N>(x, rest.grad_lambda, b) - Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d eps = 0.5 * (H + H.transpose());
    StressStrain s;
    s.strain = R * eps * R.transpose();
    s.cauchy = R * isotropic_stress(rest.lambda, rest.mu, eps) * R.transpose();
    return s;
  }
  const CorotationOptions& options() const { return options_; }

 private:
  CorotationOptions options_;
};

}  // namespace bbfem
