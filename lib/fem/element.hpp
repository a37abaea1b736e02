// Per-element precomputation for degree-p BB tetrahedra: geometry, mass,
// isotropic linear-elastic stiffness, body force, all by exact BB algebra.
#pragma once

#include <bbfem/bb/bernstein.hpp>

#include <Eigen/Core>

namespace bbfem {

/// Number of local control points of a degree-P tet.
template <int P>
constexpr int kNodes = (P + 1) * (P + 2) * (P + 3) / 6;

template <int P>
using ElementMatrix = Eigen::Matrix<double, 3 * kNodes<P>, 3 * kNodes<P>>;
template <int P>
using ElementVector = Eigen::Matrix<double, 3 * kNodes<P>, 1>;
template <int P>
using ScalarElementMatrix = Eigen::Matrix<double, kNodes<P>, kNodes<P>>;

struct ElementGeometry {
  double volume = 0;
  /// Row c is grad(lambda_c): lambda_c(x) = grad(lambda_c) . (x - x_c') + ...
  Eigen::Matrix<double, 4, 3> grad_lambda = Eigen::Matrix<double, 4, 3>::Zero();
};

/// Geometry of the tet with corners as columns. Volume is signed.
ElementGeometry element_geometry(const Eigen::Matrix<double, 3, 4>& corners);

/// Lamé parameters from Young's modulus and Poisson's ratio.
struct Lame {
  double lambda = 0, mu = 0;
};
Lame lame_from_young_poisson(double young, double poisson);

/// Scalar mass matrix rho int B_I B_J (the 3-D mass is this times I_3).
template <int P>
ScalarElementMatrix<P> mass_matrix(const ElementGeometry& g, double density);

/// Linear-elastic stiffness, 3x3 blocks (node I, node J) at (3I, 3J):
///   K_IJ = int lambda dB_I (x) dB_J + mu dB_J (x) dB_I + mu (dB_I . dB_J) I_3
/// (the Hessian of int mu eps:eps + lambda/2 tr(eps)^2), each integral from
/// gradient_product_table: int dB_I/dx_a dB_J/dx_b = V (G^T S_IJ G)_ab.
template <int P>
ElementMatrix<P> stiffness_matrix(const ElementGeometry& g, const Lame& lame);

/// Consistent body force int rho g B_I: every node gets rho g V p! 3!/(p+3)!.
template <int P>
ElementVector<P> body_force(const ElementGeometry& g, double density, const Eigen::Vector3d& accel);

}  // namespace bbfem
