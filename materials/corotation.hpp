// Corotational linear elasticity for one tetrahedral element (4 or 10
// control points), with a polar decomposition of the corner deformation
// gradient and the inversion-safe SVD fallback of Irving et al. 2004.
//
// Eigen-only leaf: nothing here knows about meshes, BB spaces or global DOF
// numbering. An element is described by its rest linear stiffness K0
// (3N x 3N, node i at entries 3i..3i+2, corners 0..3 first), its rest and
// current control-point positions, and the rest barycentric gradients.
//
// Preconditions on K0 (what every linear-elastic element stiffness
// satisfies): symmetric, positive semi-definite, and the six rigid modes
// (translations, infinitesimal rotations w x X_i about the REST positions X)
// in its null space. The exact tangent uses the rotation part of that null
// space (K0 [X_i]x = 0) to drop an analytically vanishing term.
//
// Sign conventions: f is the INTERNAL force (f = dE/dx for the consistent
// force); the equation of motion reads M a + f(x) = f_ext. The tangent is
// K = df/dx (positive definite at rest).
#pragma once

#include <Eigen/Core>

namespace bbfem {

template <int N>
using NodeVector = Eigen::Matrix<double, 3 * N, 1>;
template <int N>
using NodeMatrix = Eigen::Matrix<double, 3 * N, 3 * N>;

/// The 4 corner control points (the first 4 nodes) of an element's
/// positions, as columns.
template <int N>
Eigen::Matrix<double, 3, 4> corner_positions(const NodeVector<N>& x) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 4>>(x.data());
}

/// F of the linear part of the deformation: F = sum_c x_c (x) grad(lambda_c)
/// over the 4 corners (x: current corner positions as columns; grad_lambda
/// rows are the REST barycentric gradients).
Eigen::Matrix3d corner_deformation_gradient(const Eigen::Matrix<double, 3, 4>& x,
                                            const Eigen::Matrix<double, 4, 3>& grad_lambda);

/// F = R S with R a proper rotation (det R = +1) and S = R^T F symmetric.
struct Rotation {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  bool used_svd = false;
};

/// det F > threshold (and > 0): polar decomposition by Higham's Newton
/// iteration with determinant scaling (no SVD); S is then symmetric positive
/// definite. det F <= threshold, or det F <= 0 whatever the threshold (a
/// negative threshold never lets Newton return a reflection): SVD with the
/// reflection fix of Irving, Teran & Fedkiw 2004, so det R = +1 always and S
/// may have one negative eigenvalue (the smallest singular value, negated).
/// Should Newton not converge in 30 iterations, the SVD is used as well
/// (measured: <= 10 iterations for condition numbers of F up to 1e14; only
/// a few F with condition number 1e16 needed the fallback).
Rotation rotation_of(const Eigen::Matrix3d& F, double threshold);

/// Which element force the corotational material uses.
enum class CorotationForce {
  /// f = dE/dx, the exact gradient of E = 1/2 u^T K0 u (default): internal
  /// forces then carry no net force or torque, and energy and momenta are
  /// conserved up to the integrator.
  consistent,
  /// f = R K0 (R^T x - X), the force of the source paper (Eq. 2.112 with the
  /// corner rotation); for p = 2 not a gradient (it differs by -W^T tau).
  paper,
};

/// Which matrix the tangent returns.
enum class CorotationTangent {
  warped,     ///< R K0 R^T
  exact,      ///< df/dx of the selected force (for consistent: the Hessian of E)
  projected,  ///< the Hessian with negative eigenvalues set to 0 (consistent only)
  /// Positive semidefinite by construction, for a scheme whose one solve is
  /// the step (linearized implicit Euler): warped for an inverted element
  /// (det F <= 0), the projected Hessian otherwise, where a Cholesky test
  /// first keeps a Hessian that is semidefinite already (eigenvalues above
  /// -1e-12 tr K0; consistent only).
  semidefinite,
};

struct CorotationOptions {
  /// SVD (inversion-safe) rotation when det F <= this; polar Newton otherwise.
  double inversion_threshold = 0.0;
  CorotationForce force = CorotationForce::consistent;
  CorotationTangent tangent = CorotationTangent::exact;
  /// R counts as not differentiable when
  /// min |s_i + s_j| < singular_limit * max |s_i + s_j| (s: eigenvalues of S).
  double singular_limit = 1e-8;
};

struct CorotationInfo {
  double det_F = 1;
  bool used_svd = false;
  /// R is not differentiable here (tr S I - S nearly singular, e.g. an exact
  /// mirror image): the consistent force dropped its torque term (it is the
  /// paper force there) and the tangent is the warped one. Evaluated when
  /// the force is consistent or a non-warped tangent is asked for.
  bool rotation_singular = false;
};

/// Corotational element force and optional tangent K = df/dx, R from the
/// corner part of the deformation (one polar decomposition or SVD):
///   E = 1/2 u^T K0 u,  u_i = R^T (x_i - x_c) - (X_i - X_c),
///   consistent: f = dE/dx = R^ K0 u - W^T tau (tau = sum_i u_i x (K0 u)_i,
///               W the 3 x 12 map from corner motions to the rotation rate,
///               dR = R [W dx]x); exact tangent = the symmetric Hessian of E,
///               second derivatives of R included.
///   paper:      f = R^ K0 u (Müller & Gross 2004); exact tangent adds the
///               dR/dx terms to R K0 R^T (Barbic 2012), not symmetric.
/// X: rest positions of the N control points, x: current positions (node i
/// at 3i..3i+2, corners first); K0: rest linear stiffness; grad_lambda: rest
/// barycentric gradients. Instantiated for N = 4 and N = 10.
template <int N>
CorotationInfo corotational_force(const NodeMatrix<N>& K0, const NodeVector<N>& X,
                                  const NodeVector<N>& x,
                                  const Eigen::Matrix<double, 4, 3>& grad_lambda,
                                  const CorotationOptions& options, NodeVector<N>& f,
                                  NodeMatrix<N>* K = nullptr);

/// Elastic energy E = 1/2 u^T K0 u of the same u as the force. The
/// consistent force is its exact gradient (p = 1 and 2); the paper force is
/// for p = 1 with an isotropic K0, and for p = 2 differs from it by -W^T tau,
/// second order in the deformation.
template <int N>
double corotational_energy(const NodeMatrix<N>& K0, const NodeVector<N>& X,
                           const NodeVector<N>& x,
                           const Eigen::Matrix<double, 4, 3>& grad_lambda,
                           double inversion_threshold);

/// The corotated stiffness J^T K0 J, J = du/dx (the Gauss-Newton part of the
/// Hessian): the stiffness of the dissipation potential 1/2 beta du/dt^T K0
/// du/dt. J v = 0 for every rigid velocity v at any rotation, so stiffness
/// damping with this matrix never damps rigid motion. Where R is not
/// differentiable it is R K0 R^T (and info.rotation_singular is set).
template <int N>
CorotationInfo corotated_stiffness(const NodeMatrix<N>& K0, const NodeVector<N>& X,
                                   const NodeVector<N>& x,
                                   const Eigen::Matrix<double, 4, 3>& grad_lambda,
                                   const CorotationOptions& options, NodeMatrix<N>& Kc);

}  // namespace bbfem
