// The compressible neo-Hookean material of Bonet & Wood, a hyperelastic
// reference for the corotational model at large strain:
//   W(F) = mu/2 (I1 - 3) - mu ln J + lambda/2 (ln J)^2,  I1 = tr(F^T F), J = det F,
//   P = dW/dF = mu (F - F^-T) + lambda ln J F^-T,
// integrated over the element with a quadrature rule (element_quadrature.hpp)
// whose points and basis gradients are precomputed in ElementRest::quadrature.
// Its small-strain limit is linear elasticity with the same lambda and mu.
#pragma once

#include <bbfem/materials/material.hpp>

#include <Eigen/Core>

namespace bbfem {

struct NeoHookeanOptions {
  /// The tangent: false: the exact K = df/dx (the consistent linearization
  /// dP/dF, symmetric, indefinite where the material is unstable, e.g.
  /// strongly compressed); true: dP/dF projected to positive semidefinite at
  /// every quadrature point (eigenvalues clamped at 0), so K is positive
  /// semidefinite, for a scheme whose Newton matrix must be.
  bool projected_tangent = false;
  /// The rotation of the damping stiffness J^T K0 J (corotation.hpp): its
  /// inversion threshold; force and tangent choices there do not matter.
  double inversion_threshold = 0.0;
};

/// The neo-Hookean element (N = 4: P1, N = 10: P2). Needs rest.quadrature,
/// rest.lambda and rest.mu; the damping stiffness needs rest.K0. At a
/// state with J <= 0 at a quadrature point the energy is +infinity and the
/// force undefined: force() returns MaterialEvaluation::undefined with f
/// (and K) NaN, and the mechanical system turns that into a StateError.
template <int N>
class NeoHookeanMaterial final : public Material<N> {
 public:
  explicit NeoHookeanMaterial(const NeoHookeanOptions& options = {}) : options_(options) {}
  /// f_I = sum_q w_q P(F_q) grad B_I(q), F_q = sum_I x_I (x) grad B_I(q);
  /// K blocks sum_q w_q [mu (G_I . G_J) I + lambda g_I g_J^T + (mu - lambda
  /// ln J) g_J g_I^T], G_I the rest and g_I = F^-T G_I the spatial
  /// gradients. det_F of the result is the smallest J of the points.
  MaterialEvaluation force(const ElementRest<N>& rest, const NodeVector<N>& x, NodeVector<N>& f,
                           NodeMatrix<N>* K) const override;
  /// sum_q w_q W(F_q); +infinity when J <= 0 at a point.
  double energy(const ElementRest<N>& rest, const NodeVector<N>& x) const override;
  /// The corotated J^T K0 J of the corotational material (corotation.hpp):
  /// positive semidefinite, zero on every rigid velocity at any rotation,
  /// K0 at rest (the small-strain tangent of this material too).
  MaterialEvaluation damping_stiffness(const ElementRest<N>& rest, const NodeVector<N>& x,
                                       NodeMatrix<N>& Kd) const override;
  bool rotates() const override { return false; }
  /// Cauchy stress sigma = P F^T / J and the Euler-Almansi strain
  /// (I - (F F^T)^-1) / 2 at barycentric b (NaN where J <= 0).
  StressStrain stress_strain(const ElementRest<N>& rest, const NodeVector<N>& x, const Eigen::Vector4d& b) const override;
  const NeoHookeanOptions& options() const { return options_; }

 private:
  NeoHookeanOptions options_;
};

/// W(F) for lambda, mu (+infinity for J <= 0).
double neo_hookean_energy_density(const Eigen::Matrix3d& F, double lambda, double mu);
/// P(F) = dW/dF.
Eigen::Matrix3d neo_hookean_stress(const Eigen::Matrix3d& F, double lambda, double mu);
/// dP/dF as a 9x9 matrix, entry (3a + b, 3c + d) = dP_ab / dF_cd.
Eigen::Matrix<double, 9, 9> neo_hookean_elasticity(const Eigen::Matrix3d& F, double lambda, double mu);

}  // namespace bbfem
