// Quadrature on a tetrahedron for the materials that integrate a stress
// (the hyperelastic ones), and the gradients of the Bernstein basis at its
// points, precomputed per element at rest.
//
// Eigen-only, as the rest of materials/: the basis is written out for the
// two degrees the elements have (P1: B_c = lambda_c; P2: B_cc = lambda_c^2
// at the corners, B_ij = 2 lambda_i lambda_j on the edges), in the local
// node order of the BB space (corners 0..3, then edges 01, 02, 03, 12, 13,
// 23).
#pragma once

#include <Eigen/Core>

#include <vector>

namespace bbfem {

/// A rule on the reference tet: barycentric points and weights summing to 1.
struct TetRule {
  int degree = 0;  // polynomials of total degree <= this are integrated exactly
  std::vector<Eigen::Vector4d> points;
  std::vector<double> weights;
};

/// The positive-weight rule of the lowest point count that is exact for
/// polynomials of total degree `degree` (0..5): degree 0-1 the centroid
/// (1 point), 2 the 4-point rule of Hammer, Marlowe & Stroud (1956),
/// 3-5 the 14-point degree-5 rule of Walkington ("Quadrature on simplices of
/// arbitrary dimension", CMU 2000; also Keast 1986's positive rule). Throws
/// std::invalid_argument for another degree.
const TetRule& tet_rule(int degree);

/// Rest gradients of the N basis functions (N = 4: P1, N = 10: P2) at the
/// barycentric point b, row I = grad B_I, from the rest barycentric
/// gradients (rows of grad_lambda).
template <int N>
Eigen::Matrix<double, N, 3> bernstein_gradients(const Eigen::Matrix<double, 4, 3>& grad_lambda,
                                                const Eigen::Vector4d& b);

/// One quadrature point of an element at rest.
template <int N>
struct QuadraturePoint {
  double weight = 0;                        // rule weight times the rest volume
  Eigen::Matrix<double, N, 3> grad_B;       // rest gradients of the basis there (row I: grad B_I)
};

/// The points of `rule` on an element with rest barycentric gradients
/// grad_lambda and rest volume `volume`.
template <int N>
std::vector<QuadraturePoint<N>> element_quadrature(const TetRule& rule, const Eigen::Matrix<double, 4, 3>& grad_lambda,
                                                   double volume);

/// The rule the hyperelastic materials use by default for degree p: exact
/// for the small-strain stiffness integrand grad B_I . grad B_J, of degree
/// 2 (p - 1): the centroid for P1, the 4-point degree-2 rule for P2.
inline int default_quadrature_degree(int p) { return 2 * (p - 1); }

}  // namespace bbfem
