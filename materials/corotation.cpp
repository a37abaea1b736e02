// Corotational element force and tangent; see corotation.hpp.
//
// Sources:
// - M. Müller, M. Gross, "Interactive virtual materials", Graphics Interface
//   2004: the corotated force f = R K0 (R^T x - X) and warped stiffness
//   R K0 R^T.
// - J. Mezger, B. Thomaszewski, S. Pabst, W. Straßer, "Interactive
//   physically-based shape editing", Computer Aided Geometric Design 26(6),
//   2009 (SPM 2008): corotated quadratic tetrahedra, one rotation per
//   integration point.
// - J. Barbic, "Exact corotational linear FEM stiffness matrix", technical
//   report, USC 2012: the dR/dx terms of the exact tangent.
// - G. Irving, J. Teran, R. Fedkiw, "Invertible finite elements for robust
//   simulation of large deformation", SCA 2004, §5: rotation of an inverted
//   element from the SVD with the smallest singular value negated.
// - N. J. Higham, "Computing the polar decomposition — with applications",
//   SIAM J. Sci. Stat. Comput. 7(4), 1986, and "Functions of Matrices",
//   SIAM 2008, ch. 8: Newton's iteration X <- (g X + X^{-T}/g)/2 with the
//   determinant scaling g = |det X|^{-1/n} and the stopping test for a
//   quadratically convergent iteration.
//
// One rotation per element, from the corner (linear) part of the field.
// Mezger et al. rotate every integration point of a quadratic element. Here
// one R per element, taken from F of the corner control points, is enough:
// (1) at element scale the rotation field of a quadratic element is
//     dominated by its linear part; the quadratic part changes R across the
//     element only by O(h |grad F|), which mesh refinement drives to zero;
// (2) rigid motions are reproduced exactly: a rigidly moved element
//     x_i = Q X_i + t (edge control points included) has corner gradient
//     F = Q exactly, so R = Q, R^T x - X = Q^T t is a translation, and
//     K0 annihilates it: zero force, zero energy, no ghost forces;
// (3) the element force stays a single product with the precomputed K0
//     (no per-point stiffness re-integration), and the exact tangent only
//     involves the 12 corner DOFs.
// The price of the corner rotation: for N = 10 the force of the source paper,
// f = R K0 (R^T x - X), is not the gradient of E = 1/2 u^T K0 u
// (u = R^T x - X). With w_j the rotation rate of corner DOF j
// (dR/dx_j = R [w_j]x, the columns of W below),
//   dE/dx_j - f_j = -w_j . tau,  tau = sum_i z_i x (K0 u)_i,  z_i = R^T x_i,
// the torque of the corotated internal forces. K0 kills rigid rotations
// about X, so tau = sum_i u_i x (K0 u)_i. For P1, u is linear with the
// symmetric gradient S - I and for an isotropic K0 the stress commutes with
// it, so tau = 0. For P2, u also has a quadratic (bending) part whose
// gradient is not symmetric, so tau = O(|u|^2) != 0: a force that is not a
// gradient, pumping energy in (measured: undamped runs that blow up) and
// giving wrong large-deflection equilibria (a cantilever 24 % off the
// elastica). The default force is therefore the exact gradient
//   f = R^ K0 u - W^T tau,
// and its tangent the exact Hessian of E (derived next to the code below),
// symmetric, with the second derivatives of R through F = R S. Both need
// W, i.e. (tr S I - S)^{-1}: where two eigenvalues of S sum to zero R is
// not differentiable, and there the force drops the torque term and the
// tangent is the warped one (CorotationInfo::rotation_singular).
//
// Tests (tests/test_corotation.cpp): force against central differences of
// E and Hessian against central differences of the force at rest, deformed,
// rotated and inverted states; symmetry; zero net force and torque; rigid
// invariance; the paper force's mismatch is the torque term.

#include <bbfem/materials/corotation.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

namespace bbfem {

namespace {

/// [v]x with [v]x a = v x a.
inline Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

/// Cofactor matrix cof(A) = det(A) A^{-T}: its columns are a1 x a2, a2 x a0,
/// a0 x a1 for the columns a_k of A, and det A = a0 . (a1 x a2).
inline Eigen::Matrix3d cofactor(const Eigen::Matrix3d& A) {
  Eigen::Matrix3d C;
  C.col(0) = A.col(1).cross(A.col(2));
  C.col(1) = A.col(2).cross(A.col(0));
  C.col(2) = A.col(0).cross(A.col(1));
  return C;
}

Rotation rotation_by_svd(const Eigen::Matrix3d& F) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU();
  const Eigen::Matrix3d& V = svd.matrixV();
  Eigen::Vector3d sigma = svd.singularValues();  // decreasing, >= 0
  // Irving et al. 2004, §5: if U V^T is a reflection, negate the smallest
  // singular value and the matching column of U, so R = U V^T is a proper
  // rotation and F = U Sigma V^T still holds.
  if (U.determinant() * V.determinant() < 0) {
    U.col(2) = -U.col(2);
    sigma(2) = -sigma(2);
  }
  Rotation r;
  r.R = U * V.transpose();
  // S = R^T F = V Sigma V^T, formed so that it is symmetric by construction.
  r.S = V * sigma.asDiagonal() * V.transpose();
  r.used_svd = true;
  return r;
}

}  // namespace

Eigen::Matrix3d corner_deformation_gradient(const Eigen::Matrix<double, 3, 4>& x,
                                            const Eigen::Matrix<double, 4, 3>& grad_lambda) {
  return x * grad_lambda;
}

Rotation rotation_of(const Eigen::Matrix3d& F, double threshold) {
  const double det_F = F.determinant();
  if (!(det_F > threshold) || !(det_F > 0)) return rotation_by_svd(F);

  // Higham's Newton iteration for the orthogonal polar factor,
  //   X_{k+1} = (g_k X_k + X_k^{-T} / g_k) / 2,  g_k = |det X_k|^{-1/3},
  // which converges quadratically (after a few scaled steps) to the polar
  // factor of any nonsingular F; for det F > 0 that factor is a rotation.
  // Stopping test for a quadratically convergent iteration (Higham 2008,
  // ch. 8): near the limit ||X_{k+1} - U|| ~ ||X_k - U||^2 / 2 and
  // ||X_k - U|| ~ ||X_{k+1} - X_k||, so once the step is below
  // sqrt(2 tol) relative, X_{k+1} is accurate to ~tol = 1e-15. One more
  // step then takes it to round-off (measured: ||R^T R - I||_F <= 7e-16
  // instead of <= 2e-15 without it), at the price of 1 iteration of ~7, and
  // the loop ends without relying on a step ever falling below round-off.
  constexpr double kTol = 1e-15;
  const double step_tol = std::sqrt(2 * kTol);
  constexpr int kMaxIterations = 30;
  Eigen::Matrix3d X = F;
  bool converged = false;
  for (int it = 0; it < kMaxIterations; ++it) {
    const Eigen::Matrix3d C = cofactor(X);
    const double det = X.col(0).dot(C.col(0));
    if (!(std::abs(det) > 0) || !std::isfinite(det)) break;
    const double g = 1.0 / std::cbrt(std::abs(det));
    const Eigen::Matrix3d next = 0.5 * (g * X + C / (g * det));  // X^{-T} = C / det
    const double step = (next - X).norm();
    X = next;
    if (converged) {
      Rotation r;
      r.R = X;
      const Eigen::Matrix3d S = X.transpose() * F;
      r.S = 0.5 * (S + S.transpose());
      return r;
    }
    converged = step <= step_tol * X.norm();
  }
  return rotation_by_svd(F);  // not reached for finite F with det F > 0
}

namespace {

/// u = R^T x - X node by node, measured from the corner centroids:
///   u_i = R^T (x_i - xc) - (X_i - Xc).
/// This differs from R^T x_i - X_i by the same vector at every node, a
/// translation that K0 annihilates, so force and energy are unchanged in
/// exact arithmetic; in floating point it keeps u at the size of the
/// deformation, so a body far from where it started gets no forces of size
/// eps |K0| |x| from the cancellation.
template <int N>
NodeVector<N> corotated_displacement(const Eigen::Matrix3d& R, const NodeVector<N>& X,
                                     const NodeVector<N>& x) {
  Eigen::Vector3d xc = Eigen::Vector3d::Zero(), Xc = Eigen::Vector3d::Zero();
  for (int k = 0; k < 4; ++k) {
    xc += 0.25 * x.template segment<3>(3 * k);
    Xc += 0.25 * X.template segment<3>(3 * k);
  }
  NodeVector<N> u;
  const Eigen::Matrix3d Rt = R.transpose();
  for (int i = 0; i < N; ++i)
    u.template segment<3>(3 * i) = Rt * (x.template segment<3>(3 * i) - xc) - (X.template segment<3>(3 * i) - Xc);
  return u;
}

/// Everything the force and its tangents need of R's derivative.
struct RotationRate {
  Eigen::Matrix3d Tinv;            // (tr S I - S)^{-1}
  Eigen::Matrix<double, 3, 12> W;  // corner DOF j -> w_j, dR/dx_j = R [w_j]x
};

/// W of the corner rotation, or false where R is not differentiable.
/// Differentiate F = R S with S symmetric:
///   R^T dF = W S + dS,  W = R^T dR skew, W = [w]x,
///   R^T dF - dF^T R = [w]x S + S [w]x = [(tr S I - S) w]x,
/// the last identity holding for every symmetric S (Barbic 2012). Hence
///   w = T^{-1} axial(R^T dF - dF^T R),  T = tr(S) I - S,  dR = R [w]x.
/// T has eigenvalues s_j + s_k (s: eigenvalues of S); if one vanishes the
/// rotation is not differentiable (e.g. a mirror-inverted element,
/// S ~ diag(1, 1, -1)). Corner DOF j = 3c + a moves x_c along e_a:
/// dF = e_a g_c^T (g_c = row c of grad_lambda), R^T dF = r_a g_c^T with
/// r_a = R^T e_a, and axial(r g^T - g r^T) = g x r, so
/// w_j = T^{-1} (g_c x r_a).
bool rotation_rate(const Rotation& rot, const Eigen::Matrix<double, 4, 3>& grad_lambda,
                   double singular_limit, RotationRate& out) {
  const Eigen::Matrix3d& S = rot.S;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(S, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d s = eig.eigenvalues();
  const Eigen::Vector3d pair_sums(s(1) + s(2), s(0) + s(2), s(0) + s(1));
  const double largest = pair_sums.cwiseAbs().maxCoeff();
  const double smallest = pair_sums.cwiseAbs().minCoeff();
  if (!(smallest >= singular_limit * largest) || !(largest > 0)) return false;
  Eigen::Matrix3d T = -S;
  T.diagonal().array() += S.trace();
  out.Tinv = T.inverse();
  const Eigen::Matrix3d Rt = rot.R.transpose();
  for (int c = 0; c < 4; ++c) {
    const Eigen::Vector3d g = grad_lambda.row(c).transpose();
    for (int a = 0; a < 3; ++a) out.W.col(3 * c + a) = out.Tinv * g.cross(Rt.col(a));
  }
  return true;
}

/// R^ P: every 3-row block of P rotated by R.
template <int N, int C>
Eigen::Matrix<double, 3 * N, C> rotate_rows(const Eigen::Matrix3d& R, const Eigen::Matrix<double, 3 * N, C>& P) {
  Eigen::Matrix<double, 3 * N, C> out;
  for (int i = 0; i < N; ++i) out.template middleRows<3>(3 * i).noalias() = R * P.template middleRows<3>(3 * i);
  return out;
}

/// P = K0 U, U stacking [u_i]x (3N x 3), as a sum over column blocks:
/// small fixed-size products over contiguous columns (a plain K0 * U goes
/// through Eigen's GEMM packing, a lazy product through strided rows).
template <int N>
Eigen::Matrix<double, 3 * N, 3> stiffness_times_cross(const NodeMatrix<N>& K0, const NodeVector<N>& u) {
  Eigen::Matrix<double, 3 * N, 3> P = Eigen::Matrix<double, 3 * N, 3>::Zero();
  for (int i = 0; i < N; ++i)
    P.noalias() += K0.template middleCols<3>(3 * i) * cross_matrix(u.template segment<3>(3 * i));
  return P;
}

/// U^T K0 U = U^T P = -sum_i [u_i]x P_i ([u_i]x^T = -[u_i]x), P = K0 U.
template <int N>
Eigen::Matrix3d cross_stiffness_cross(const NodeVector<N>& u, const Eigen::Matrix<double, 3 * N, 3>& P) {
  Eigen::Matrix3d B = Eigen::Matrix3d::Zero();
  for (int i = 0; i < N; ++i) B.noalias() -= cross_matrix(u.template segment<3>(3 * i)) * P.template middleRows<3>(3 * i);
  return B;
}

/// The warped tangent R K0 R^T, block by block (no 3N x 3N block-diagonal R).
template <int N>
void warped(const NodeMatrix<N>& K0, const Eigen::Matrix3d& R, NodeMatrix<N>& K) {
  const Eigen::Matrix3d Rt = R.transpose();
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < N; ++i)
      K.template block<3, 3>(3 * i, 3 * j) = R * K0.template block<3, 3>(3 * i, 3 * j) * Rt;
}

/// K += G W + W^T G^T in the corner rows and columns (G: 3N x 3), and
/// K_cc += W^T B W.
template <int N>
void add_rotation_terms(const Eigen::Matrix<double, 3 * N, 3>& G, const Eigen::Matrix3d& B,
                        const Eigen::Matrix<double, 3, 12>& W, NodeMatrix<N>& K) {
  const Eigen::Matrix<double, 3 * N, 12> GW = G * W;
  K.template leftCols<12>() += GW;
  K.template topRows<12>() += GW.transpose();
  K.template topLeftCorner<12, 12>().noalias() += W.transpose() * B * W;
}

}  // namespace

template <int N>
CorotationInfo corotational_force(const NodeMatrix<N>& K0, const NodeVector<N>& X,
                                  const NodeVector<N>& x,
                                  const Eigen::Matrix<double, 4, 3>& grad_lambda,
                                  const CorotationOptions& options, NodeVector<N>& f,
                                  NodeMatrix<N>* K) {
  const Eigen::Matrix3d F = corner_deformation_gradient(corner_positions<N>(x), grad_lambda);
  CorotationInfo info;
  info.det_F = F.determinant();
  const Rotation rot = rotation_of(F, options.inversion_threshold);
  info.used_svd = rot.used_svd;
  const Eigen::Matrix3d& R = rot.R;
  const bool consistent = options.force == CorotationForce::consistent;
  const bool want_tangent = K && options.tangent != CorotationTangent::warped;

  const NodeVector<N> u = corotated_displacement<N>(R, X, x);
  const NodeVector<N> y = K0 * u;  // corotated internal force
  for (int i = 0; i < N; ++i) f.template segment<3>(3 * i) = R * y.template segment<3>(3 * i);

  RotationRate rate;
  bool smooth = false;
  if (consistent || want_tangent) {
    smooth = rotation_rate(rot, grad_lambda, options.singular_limit, rate);
    info.rotation_singular = !smooth;
  }
  // tau = sum_i u_i x y_i: the net torque of the corotated forces (K0 kills
  // the rotations about X, so z_i = R^T x_i may be replaced by u_i).
  Eigen::Vector3d tau = Eigen::Vector3d::Zero();
  if (consistent && smooth) {
    for (int i = 0; i < N; ++i) tau += u.template segment<3>(3 * i).cross(y.template segment<3>(3 * i));
    // dE/dx_j = f_j - w_j . tau (see the opening comment).
    f.template head<12>().noalias() -= rate.W.transpose() * tau;
  }
  if (!K) return info;
  warped<N>(K0, R, *K);
  if (!want_tangent || !smooth) return info;
  // An inverted element's Hessian is far from semidefinite, and clamping
  // its negative part leaves those directions with no stiffness at all: a
  // one-solve step at a large h then throws the nodes off (measured: an
  // inverted cube at h = 1 s). Its warped tangent is semidefinite and stiff.
  if (options.tangent == CorotationTangent::semidefinite && !(info.det_F > 0)) return info;

  const Eigen::Matrix<double, 3 * N, 3> P = stiffness_times_cross<N>(K0, u);
  // Q = R^ (K0 U - Y), Y stacking [y_i]x.
  Eigen::Matrix<double, 3 * N, 3> Q;
  for (int i = 0; i < N; ++i)
    Q.template middleRows<3>(3 * i).noalias() =
        R * (P.template middleRows<3>(3 * i) - cross_matrix(y.template segment<3>(3 * i)));

  if (!consistent) {
    // Jacobian of the paper force (Barbic 2012), for one direction dx:
    //   df = dR^ y + R^ K0 dR^T x + R^ K0 R^T dx,
    //   dR^ y        : R (w x y_i) = -R [y_i]x w,
    //   R^ K0 dR^T x : dR^T x_i = -[w]x z_i = [z_i]x w, so R^ K0 Z w,
    // Z stacking [z_i]x; K0 Z = K0 U (K0 kills the rotations about X and
    // the translations). So K += R^ (K0 U - Y) W in the corner columns.
    K->template leftCols<12>().noalias() += Q * rate.W;
    return info;
  }

  // Hessian of E = 1/2 u^T K0 u. Along a line x + e dx (F linear in x):
  //   d2E = du^T K0 du + y . d2u,
  //   du_i  = R^T dx_i + [z_i]x w           (translation part killed by K0),
  //   d2u_i = d2R^T z~_i + 2 dR^T dx_i,     z~_i = x_i - x_c,
  //   d2R   = R ([w]x [w]x + [dw]x).
  // Gauss-Newton part du^T K0 du with K0 Z = K0 U:
  //   R^ K0 R^T + R^ P W + W^T P^T R^T + W^T U^T K0 U W.
  // 2 y . dR^T dx_i = 2 w . (y_i x R^T dx_i): -R^ Y W and its transpose.
  // y . [w]x[w]x z_i summed: w^T A w, A = sym(sum y_i z_i^T) - (sum y_i.z_i) I.
  // -y . [dw]x z_i summed: -dw . tau. dw follows from differentiating
  // T w = a(dF) once more (S = R^T F, dS = R^T dF - [w]x S, d2F = 0):
  //   T dw = da - dT w,  da = -axial([w]x G + G^T [w]x),
  //   dT = tr(dS) I - dS, G = R^T dF.
  // For G = r g^T (one corner DOF) axial([w]x G + G^T [w]x) = g x (w x r)
  // = (g.r) w - (g.w) r, and with tau' = T^{-1} tau the bilinear form of
  // -dw . tau is
  //   b(j, k) = 2 (r_k.g_k)(tau'.w_j) - 2 (tau'.r_k)(g_k.w_j) + tau'.(w_j x S w_k),
  // symmetrized below (only its quadratic form is determined).
  Eigen::Matrix3d B = cross_stiffness_cross<N>(u, P);  // U^T K0 U, then + A
  Eigen::Matrix3d YZ = Eigen::Matrix3d::Zero();         // sum y_i z_i^T
  Eigen::Vector3d Xc = Eigen::Vector3d::Zero();
  for (int k = 0; k < 4; ++k) Xc += 0.25 * X.template segment<3>(3 * k);
  for (int i = 0; i < N; ++i) {
    const Eigen::Vector3d zi = u.template segment<3>(3 * i) + (X.template segment<3>(3 * i) - Xc);
    YZ.noalias() += y.template segment<3>(3 * i) * zi.transpose();
  }
  B += 0.5 * (YZ + YZ.transpose());
  B.diagonal().array() -= YZ.trace();
  add_rotation_terms<N>(Q, B, rate.W, *K);

  const Eigen::Vector3d tp = rate.Tinv * tau;
  const Eigen::Vector3d Rtp = R * tp;
  const Eigen::Matrix<double, 12, 1> Wt = rate.W.transpose() * tp;
  Eigen::Matrix<double, 12, 12> C = -rate.W.transpose() * cross_matrix(tp) * rot.S * rate.W;
  for (int c = 0; c < 4; ++c) {
    const Eigen::Vector3d g = grad_lambda.row(c).transpose();
    const Eigen::Vector3d Rg = R * g;  // (r_a . g_c) for a = 0, 1, 2
    const Eigen::Matrix<double, 12, 1> Wg = rate.W.transpose() * g;
    C.template middleCols<3>(3 * c).noalias() += 2 * Wt * Rg.transpose() - 2 * Wg * Rtp.transpose();
  }
  K->template topLeftCorner<12, 12>() += 0.5 * (C + C.transpose());

  bool project = options.tangent == CorotationTangent::projected;
  if (options.tangent == CorotationTangent::semidefinite) {
    // Cholesky of K + delta I succeeds when the smallest eigenvalue of K is
    // above -delta (delta = 1e-12 tr K0: the rigid modes' zeros and their
    // round-off): such a K is kept, for a tenth of an eigensolve's cost.
    NodeMatrix<N> shifted = *K;
    shifted.diagonal().array() += 1e-12 * K0.trace();
    project = Eigen::LLT<NodeMatrix<N>>(shifted).info() != Eigen::Success;
  }
  if (project) {
    // Clamp the element Hessian to positive semidefinite (Teran et al. 2005
    // project per element, here on the whole element matrix).
    Eigen::SelfAdjointEigenSolver<NodeMatrix<N>> eig(*K);
    const auto lambda = eig.eigenvalues().cwiseMax(0.0);
    *K = eig.eigenvectors() * lambda.asDiagonal() * eig.eigenvectors().transpose();
  }
  return info;
}

template <int N>
CorotationInfo corotated_stiffness(const NodeMatrix<N>& K0, const NodeVector<N>& X,
                                   const NodeVector<N>& x,
                                   const Eigen::Matrix<double, 4, 3>& grad_lambda,
                                   const CorotationOptions& options, NodeMatrix<N>& Kc) {
  const Eigen::Matrix3d F = corner_deformation_gradient(corner_positions<N>(x), grad_lambda);
  CorotationInfo info;
  info.det_F = F.determinant();
  const Rotation rot = rotation_of(F, options.inversion_threshold);
  info.used_svd = rot.used_svd;
  warped<N>(K0, rot.R, Kc);
  RotationRate rate;
  if (!rotation_rate(rot, grad_lambda, options.singular_limit, rate)) {
    info.rotation_singular = true;
    return info;
  }
  // J = du/dx = R^T (blockwise) + Z W, K0 J = K0 R^T + K0 U W, so
  // J^T K0 J = R^ K0 R^T + R^ P W + W^T P^T R^T + W^T U^T K0 U W.
  const NodeVector<N> u = corotated_displacement<N>(rot.R, X, x);
  const Eigen::Matrix<double, 3 * N, 3> P = stiffness_times_cross<N>(K0, u);
  add_rotation_terms<N>(rotate_rows<N, 3>(rot.R, P), cross_stiffness_cross<N>(u, P), rate.W, Kc);
  return info;
}

template <int N>
double corotational_energy(const NodeMatrix<N>& K0, const NodeVector<N>& X,
                           const NodeVector<N>& x,
                           const Eigen::Matrix<double, 4, 3>& grad_lambda,
                           double inversion_threshold) {
  const Eigen::Matrix3d F = corner_deformation_gradient(corner_positions<N>(x), grad_lambda);
  const Rotation rot = rotation_of(F, inversion_threshold);
  const NodeVector<N> u = corotated_displacement<N>(rot.R, X, x);
  return 0.5 * u.dot(K0 * u);
}

#define BBFEM_COROTATION_INSTANTIATE(N)                                                        \
  template CorotationInfo corotational_force<N>(                                               \
      const NodeMatrix<N>&, const NodeVector<N>&, const NodeVector<N>&,                        \
      const Eigen::Matrix<double, 4, 3>&, const CorotationOptions&, NodeVector<N>&,            \
      NodeMatrix<N>*);                                                                         \
  template CorotationInfo corotated_stiffness<N>(                                              \
      const NodeMatrix<N>&, const NodeVector<N>&, const NodeVector<N>&,                        \
      const Eigen::Matrix<double, 4, 3>&, const CorotationOptions&, NodeMatrix<N>&);           \
  template double corotational_energy<N>(const NodeMatrix<N>&, const NodeVector<N>&,           \
                                         const NodeVector<N>&,                                 \
                                         const Eigen::Matrix<double, 4, 3>&, double);
BBFEM_COROTATION_INSTANTIATE(4)
BBFEM_COROTATION_INSTANTIATE(10)
#undef BBFEM_COROTATION_INSTANTIATE

}  // namespace bbfem
