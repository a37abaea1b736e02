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
// Sign conventions: f is the INTERNAL force, f = dE/dx (for a P1 element
// exactly, see below); the equation of motion reads M a + f(x) = f_ext.
// The tangent is K = df/dx (positive definite at rest).
#pragma once

#include <Eigen/Core>

namespace bbfem {

template <int N>
using NodeVector = Eigen::Matrix<double, 3 * N, 1>;
template <int N>
using NodeMatrix = Eigen::Matrix<double, 3 * N, 3 * N>;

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

struct CorotationOptions {
  /// SVD (inversion-safe) rotation when det F <= this; polar Newton otherwise.
  double inversion_threshold = 0.0;
  /// Add the dR/dx terms (Barbic 2012) to the warped tangent R K0 R^T.
  bool exact_tangent = false;
  /// The exact tangent falls back to the warped one when
  /// min |s_i + s_j| < singular_limit * max |s_i + s_j| (s: eigenvalues of S).
  double singular_limit = 1e-8;
};

struct CorotationInfo {
  double det_F = 1;
  bool used_svd = false;
  /// The exact tangent was asked for but (tr S I - S) is (nearly) singular:
  /// the warped tangent was returned for this element. Only evaluated when
  /// the exact tangent is asked for.
  bool tangent_fallback = false;
};

/// Corotational element force f = R K0 (R^T x - X) (Müller & Gross 2004),
/// R from the corner part of the deformation, optional tangent K = df/dx:
///   warped (default): K = R K0 R^T,
///   exact:            warped + the dR/dx terms (Barbic 2012), nonzero only
///                     in the 12 corner columns; not symmetric in general
///                     (it is for P1 with an isotropic K0, where f = dE/dx).
///                     Cost measured (force + tangent, one core, -O3):
///                     ~1.7-2x the warped evaluation for N = 4 and N = 10.
/// X: rest positions of the N control points, x: current positions (node i
/// at 3i..3i+2, corners first); K0: rest linear stiffness; grad_lambda: rest
/// barycentric gradients. Instantiated for N = 4 and N = 10.
template <int N>
CorotationInfo corotational_force(const NodeMatrix<N>& K0, const NodeVector<N>& X,
                                  const NodeVector<N>& x,
                                  const Eigen::Matrix<double, 4, 3>& grad_lambda,
                                  const CorotationOptions& options, NodeVector<N>& f,
                                  NodeMatrix<N>* K = nullptr);

/// Elastic energy 1/2 (R^T x - X)^T K0 (R^T x - X), same R as the force.
/// For N = 4 with an isotropic K0 the force above is exactly its gradient.
/// For N = 10 it is not (R is taken from the corners only):
///   dE/dx = f - W^T tau,  tau = sum_i u_i x (K0 u)_i,  u = R^T x - X,
/// W the 3 x 12 map from corner motions to the rotation rate (see
/// corotation.cpp). The mismatch is second order in the deformation,
/// i.e. first order relative to f: measured |dE/dx - f| / |f| ~ 0.1-0.3 at
/// displacements of 10% of the element size, ~1e-3 at 0.1%. So a P2
/// corotational force is not conservative; energy balances computed with
/// this E drift accordingly.
template <int N>
double corotational_energy(const NodeMatrix<N>& K0, const NodeVector<N>& X,
                           const NodeVector<N>& x,
                           const Eigen::Matrix<double, 4, 3>& grad_lambda,
                           double inversion_threshold);

}  // namespace bbfem
