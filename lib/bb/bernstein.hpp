// Bernstein–Bézier polynomials of degree p on a tetrahedron, in barycentric
// coordinates lambda_0..3:
//   B_I = p! / (i! j! k! l!) lambda_0^i lambda_1^j lambda_2^k lambda_3^l,  |I| = p.
// Everything here is exact algebra on multi-indices (no quadrature); the
// formulas are the standard ones of Lai & Schumaker, "Spline Functions on
// Triangulations" (2007), ch. 2 and 15, and Ainsworth, Andriamaro & Davydov,
// "Bernstein–Bézier finite elements of arbitrary order" (SISC 2011).
#pragma once

#include <Eigen/Core>

#include <array>
#include <vector>

namespace bbfem {

using MultiIndex = std::array<int, 4>;

/// n choose k as a double (exact for the small arguments used here); 0 when
/// k < 0 or k > n.
double binomial(int n, int k);
double factorial(int n);

/// All multi-indices of degree p in the library's local order: by the number
/// of non-zero entries (vertices, then edges, faces, interior), then
/// lexicographically descending. For p = 2 this is the 4 vertices
/// 2e_0..2e_3 followed by the edges (01, 02, 03, 12, 13, 23).
const std::vector<MultiIndex>& multi_indices(int p);

/// Position of I in multi_indices(|I|), or -1 if I has a negative entry.
int index_of(const MultiIndex& I);

int degree_of(const MultiIndex& I);

/// int_T B_I dV = V p! 3! / (p+3)!, the same for every I.
double integral(int p, double volume);

/// B_I^p B_J^q = product_coefficient(I, J) * B_{I+J}^{p+q}, with
/// coefficient prod_c C(I_c + J_c, I_c) / C(p+q, p).
double product_coefficient(const MultiIndex& I, const MultiIndex& J);

/// int_T B_I B_J dV.
double product_integral(const MultiIndex& I, const MultiIndex& J, double volume);

/// Value of B_I at barycentric coordinates lambda.
double evaluate(const MultiIndex& I, const Eigen::Vector4d& lambda);

/// Value of sum_I c_I B_I at lambda for coefficients in multi_indices(p) order
/// (de Casteljau-free direct sum: p <= 3 here).
double evaluate(int p, const Eigen::VectorXd& coefficients, const Eigen::Vector4d& lambda);

/// Derivative of B_I (degree p) along x_a, as coefficients of degree p-1
/// polynomials: dB_I/dx_a = p sum_c grad_lambda(c, a) B^{p-1}_{I - e_c}.
/// Returns the coefficient vector in multi_indices(p-1) order. grad_lambda
/// holds the barycentric gradients as rows.
Eigen::VectorXd derivative(const MultiIndex& I, const Eigen::Matrix<double, 4, 3>& grad_lambda,
                           int a);

/// The domain point of I on a tet with corners x: sum_c I_c x_c / p.
Eigen::Vector3d domain_point(const MultiIndex& I, const Eigen::Matrix<double, 3, 4>& corners);

/// Geometry-free table for gradient products. For degree p and local indices
/// i, j of multi_indices(p), entry (i, j) is the 4x4 matrix S with
///   int_T dB_i/dx_a dB_j/dx_b dV = V (G^T S G)_{ab},
/// G the 4x3 matrix of barycentric gradients:
///   S_cd = p^2 / V int_T B^{p-1}_{I-e_c} B^{p-1}_{J-e_d} dV.
const std::vector<Eigen::Matrix4d>& gradient_product_table(int p);

/// Geometry-free scalar mass table: (i, j) -> int B_i B_j dV / V.
const Eigen::MatrixXd& mass_table(int p);

}  // namespace bbfem
