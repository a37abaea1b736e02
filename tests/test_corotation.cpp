// Tests of the corotational element (materials/corotation.hpp): polar / SVD
// rotations, rigid-motion invariance, warped and exact tangents against
// finite differences, force vs energy gradient, inverted, flattened and
// degenerate elements.
//
// Self-contained on purpose (only corotation.hpp, Eigen and gtest): the rest
// stiffness K0 is built here from the textbook formula
//   K0 = sum_q w_q V B_q^T D B_q
// (Voigt strain-displacement matrix B, isotropic D), with the P1 basis
// lambda_c or the quadratic Bernstein basis lambda_c^2 (corners) and
// 2 lambda_a lambda_b (edges (a, b) in the order 01 02 03 12 13 23), whose
// rest control points are the corners and the edge midpoints. The strain of
// a P2 field is linear, so the integrand is quadratic and the 4-point rule
// with a = (5 + 3 sqrt 5)/20, b = (5 - sqrt 5)/20 is exact.
#include <bbfem/materials/corotation.hpp>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <type_traits>
#include <vector>

namespace {

using bbfem::CorotationInfo;
using bbfem::CorotationOptions;
using bbfem::NodeMatrix;
using bbfem::NodeVector;
using Mat34 = Eigen::Matrix<double, 3, 4>;
using Mat43 = Eigen::Matrix<double, 4, 3>;

constexpr int kEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

double gaussian(std::mt19937& rng) { return std::normal_distribution<double>(0.0, 1.0)(rng); }
double uniform(std::mt19937& rng, double a, double b) {
  return std::uniform_real_distribution<double>(a, b)(rng);
}
Eigen::Vector3d random_vector(std::mt19937& rng) {
  // One draw per statement: the order of evaluation of function arguments
  // is unspecified (GCC and Clang differ), and the tests must see the same
  // numbers with either compiler.
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v(i) = gaussian(rng);
  return v;
}
Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  Eigen::Vector4d c;
  for (int i = 0; i < 4; ++i) c(i) = gaussian(rng);
  return Eigen::Quaterniond(c(0), c(1), c(2), c(3)).normalized().toRotationMatrix();
}
/// Rotation by a large angle (>= 0.5 rad) about a random axis.
Eigen::Matrix3d large_rotation(std::mt19937& rng) {
  const double angle = uniform(rng, 0.5, 3.0);
  const Eigen::Vector3d axis = random_vector(rng).normalized();
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

/// Rest barycentric gradients, independent of the library: lambda_{1..3} =
/// J^{-1} (x - x_0) with J = [x1 - x0, x2 - x0, x3 - x0].
Mat43 barycentric_gradients(const Mat34& c) {
  Eigen::Matrix3d J;
  J << c.col(1) - c.col(0), c.col(2) - c.col(0), c.col(3) - c.col(0);
  const Eigen::Matrix3d Jinv = J.inverse();
  Mat43 G;
  G.bottomRows<3>() = Jinv;
  G.row(0) = -Jinv.colwise().sum();
  return G;
}

/// Control points of the identity map: corners, then edge midpoints.
template <int N>
NodeVector<N> rest_nodes(const Mat34& c) {
  NodeVector<N> X;
  for (int k = 0; k < 4; ++k) X.template segment<3>(3 * k) = c.col(k);
  if constexpr (N == 10)
    for (int e = 0; e < 6; ++e)
      X.template segment<3>(12 + 3 * e) = 0.5 * (c.col(kEdges[e][0]) + c.col(kEdges[e][1]));
  return X;
}

/// Gradients (rows) of the N basis functions at barycentric point l.
template <int N>
Eigen::Matrix<double, N, 3> basis_gradients(const Mat43& G, const Eigen::Vector4d& l) {
  Eigen::Matrix<double, N, 3> dB;
  if constexpr (N == 4) {
    dB = G;
  } else {
    for (int c = 0; c < 4; ++c) dB.row(c) = 2 * l(c) * G.row(c);
    for (int e = 0; e < 6; ++e) {
      const int a = kEdges[e][0], b = kEdges[e][1];
      dB.row(4 + e) = 2 * (l(a) * G.row(b) + l(b) * G.row(a));
    }
  }
  return dB;
}

/// Isotropic linear-elastic stiffness by quadrature of B^T D B.
template <int N>
NodeMatrix<N> linear_stiffness(const Mat34& c, double lambda, double mu) {
  Eigen::Matrix3d J;
  J << c.col(1) - c.col(0), c.col(2) - c.col(0), c.col(3) - c.col(0);
  const double volume = J.determinant() / 6;
  const Mat43 G = barycentric_gradients(c);
  Eigen::Matrix<double, 6, 6> D = Eigen::Matrix<double, 6, 6>::Zero();
  D.topLeftCorner<3, 3>().setConstant(lambda);
  D.topLeftCorner<3, 3>().diagonal().array() += 2 * mu;
  D.bottomRightCorner<3, 3>().diagonal().setConstant(mu);
  const double a = (5 + 3 * std::sqrt(5.0)) / 20, b = (5 - std::sqrt(5.0)) / 20;
  NodeMatrix<N> K = NodeMatrix<N>::Zero();
  for (int q = 0; q < 4; ++q) {
    Eigen::Vector4d l = Eigen::Vector4d::Constant(b);
    l(q) = a;
    const Eigen::Matrix<double, N, 3> dB = basis_gradients<N>(G, l);
    Eigen::Matrix<double, 6, 3 * N> B = Eigen::Matrix<double, 6, 3 * N>::Zero();
    for (int i = 0; i < N; ++i) {
      const double dx = dB(i, 0), dy = dB(i, 1), dz = dB(i, 2);
      B(0, 3 * i) = dx;
      B(1, 3 * i + 1) = dy;
      B(2, 3 * i + 2) = dz;
      B(3, 3 * i + 1) = dz;  // gamma_yz
      B(3, 3 * i + 2) = dy;
      B(4, 3 * i) = dz;  // gamma_xz
      B(4, 3 * i + 2) = dx;
      B(5, 3 * i) = dy;  // gamma_xy
      B(5, 3 * i + 1) = dx;
    }
    K += (volume / 4) * B.transpose() * D * B;
  }
  return K;
}

template <int N>
struct Element {
  Mat34 corners;
  Mat43 G;
  NodeVector<N> X;
  NodeMatrix<N> K0;
  double size = 1;  // longest edge
};

/// A random well-shaped tet of size ~h near the origin, positively oriented.
template <int N>
Element<N> random_element(std::mt19937& rng, double h = 1.0) {
  Mat34 ref;
  ref << 0, 1, 0, 0,  //
      0, 0, 1, 0,     //
      0, 0, 0, 1;
  Element<N> e;
  for (;;) {
    const Eigen::Matrix3d Q = random_rotation(rng);
    const Eigen::Vector3d t = 0.3 * h * random_vector(rng);
    for (int k = 0; k < 4; ++k)
      e.corners.col(k) = Q * (h * ref.col(k) + 0.25 * h * random_vector(rng)) + t;
    Eigen::Matrix3d J;
    J << e.corners.col(1) - e.corners.col(0), e.corners.col(2) - e.corners.col(0),
        e.corners.col(3) - e.corners.col(0);
    double longest = 0;
    for (const auto& ed : kEdges)
      longest = std::max(longest, (e.corners.col(ed[0]) - e.corners.col(ed[1])).norm());
    // Volume at least 1/4 of the reference tet's relative to the longest edge.
    if (J.determinant() > 0.25 * std::pow(longest, 3) / std::pow(std::sqrt(2.0), 3)) {
      e.size = longest;
      break;
    }
  }
  e.G = barycentric_gradients(e.corners);
  e.X = rest_nodes<N>(e.corners);
  const double young = uniform(rng, 0.5, 2.0), nu = uniform(rng, 0.1, 0.45);
  e.K0 = linear_stiffness<N>(e.corners, young * nu / ((1 + nu) * (1 - 2 * nu)), young / (2 * (1 + nu)));
  return e;
}

template <int N>
NodeVector<N> rigid_motion(const NodeVector<N>& X, const Eigen::Matrix3d& Q, const Eigen::Vector3d& t) {
  NodeVector<N> x;
  for (int i = 0; i < N; ++i) x.template segment<3>(3 * i) = Q * X.template segment<3>(3 * i) + t;
  return x;
}

template <int N>
NodeVector<N> random_field(std::mt19937& rng) {
  NodeVector<N> d;
  for (int i = 0; i < 3 * N; ++i) d(i) = gaussian(rng);
  return d;
}

template <int N>
Eigen::Matrix3d corner_F(const Element<N>& e, const NodeVector<N>& x) {
  Mat34 c;
  for (int k = 0; k < 4; ++k) c.col(k) = x.template segment<3>(3 * k);
  return bbfem::corner_deformation_gradient(c, e.G);
}

template <int N>
NodeVector<N> force(const Element<N>& e, const NodeVector<N>& x, const CorotationOptions& o,
                    CorotationInfo* info = nullptr) {
  NodeVector<N> f;
  const CorotationInfo i = bbfem::corotational_force<N>(e.K0, e.X, x, e.G, o, f);
  if (info) *info = i;
  return f;
}

template <int N>
NodeMatrix<N> tangent(const Element<N>& e, const NodeVector<N>& x, CorotationOptions o, bool exact,
                      CorotationInfo* info = nullptr) {
  o.tangent = exact ? bbfem::CorotationTangent::exact : bbfem::CorotationTangent::warped;
  NodeVector<N> f;
  NodeMatrix<N> K;
  K.setConstant(std::nan(""));
  const CorotationInfo i = bbfem::corotational_force<N>(e.K0, e.X, x, e.G, o, f, &K);
  if (info) *info = i;
  return K;
}

/// Central differences of the force, step = rel_step * element size.
template <int N>
NodeMatrix<N> fd_tangent(const Element<N>& e, const NodeVector<N>& x, const CorotationOptions& o,
                         double rel_step = 1e-6) {
  const double step = rel_step * e.size;
  NodeMatrix<N> K;
  for (int j = 0; j < 3 * N; ++j) {
    NodeVector<N> xp = x, xm = x;
    xp(j) += step;
    xm(j) -= step;
    K.col(j) = (force<N>(e, xp, o) - force<N>(e, xm, o)) / (2 * step);
  }
  return K;
}

template <int N>
NodeVector<N> fd_energy_gradient(const Element<N>& e, const NodeVector<N>& x, double threshold,
                                 double rel_step = 1e-6) {
  const double step = rel_step * e.size;
  NodeVector<N> g;
  for (int j = 0; j < 3 * N; ++j) {
    NodeVector<N> xp = x, xm = x;
    xp(j) += step;
    xm(j) -= step;
    g(j) = (bbfem::corotational_energy<N>(e.K0, e.X, xp, e.G, threshold) -
            bbfem::corotational_energy<N>(e.K0, e.X, xm, e.G, threshold)) /
           (2 * step);
  }
  return g;
}

CorotationOptions paper_options() {
  CorotationOptions o;
  o.force = bbfem::CorotationForce::paper;
  return o;
}

template <typename A, typename B>
double rel_diff(const A& a, const B& b) {
  return (a - b).norm() / b.norm();
}

/// x = Q (X + delta * size * d) + t with a random direction d, |d_i| ~ 1.
template <int N>
NodeVector<N> deformed(std::mt19937& rng, const Element<N>& e, double delta, const Eigen::Matrix3d& Q,
                       const Eigen::Vector3d& t) {
  const NodeVector<N> d = random_field<N>(rng) / std::sqrt(3.0);
  return rigid_motion<N>(NodeVector<N>(e.X + delta * e.size * d), Q, t);
}

// ---------------------------------------------------------------------------

TEST(Corotation, ReferenceStiffnessHasRigidNullSpace) {
  std::mt19937 rng(11);
  auto check = [](const auto& e) {
    constexpr int N = std::decay_t<decltype(e.X)>::RowsAtCompileTime / 3;
    const double scale = e.K0.norm() * e.X.norm();
    EXPECT_LT((e.K0 - e.K0.transpose()).norm(), 1e-14 * e.K0.norm());
    for (int k = 0; k < 3; ++k) {
      NodeVector<N> t, r;
      for (int i = 0; i < N; ++i) {
        t.template segment<3>(3 * i) = Eigen::Vector3d::Unit(k);
        r.template segment<3>(3 * i) = Eigen::Vector3d::Unit(k).cross(e.X.template segment<3>(3 * i));
      }
      EXPECT_LT((e.K0 * t).norm(), 1e-13 * e.K0.norm());
      EXPECT_LT((e.K0 * r).norm(), 1e-13 * scale);
    }
    // Exactly 6 zero eigenvalues, the rest positive.
    Eigen::SelfAdjointEigenSolver<NodeMatrix<N>> eig(e.K0);
    const auto& ev = eig.eigenvalues();
    for (int i = 0; i < 6; ++i) EXPECT_LT(std::abs(ev(i)), 1e-12 * ev(3 * N - 1));
    EXPECT_GT(ev(6), 1e-4 * ev(3 * N - 1));
  };
  for (int k = 0; k < 5; ++k) {
    check(random_element<4>(rng));
    check(random_element<10>(rng));
  }
}

TEST(Corotation, RotationOfPolarAndSvd) {
  std::mt19937 rng(1);
  int polar = 0, svd = 0;
  double worst_orth = 0, worst_det = 0, worst_sym = 0, worst_backward = 0;  // Newton path, Gaussian F
  for (int k = 0; k < 400; ++k) {
    Eigen::Matrix3d F;
    for (int i = 0; i < 9; ++i) F(i) = gaussian(rng);
    if (k % 4 == 3) {  // badly conditioned: singular values 1, 1e-3, 1e-6 (x random orthogonal)
      Eigen::JacobiSVD<Eigen::Matrix3d> s(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
      F = s.matrixU() * Eigen::Vector3d(1, 1e-3, 1e-6).asDiagonal() * s.matrixV().transpose();
    }
    const double det = F.determinant();
    const bbfem::Rotation r = bbfem::rotation_of(F, 0.0);
    const Eigen::Matrix3d& R = r.R;
    const Eigen::Matrix3d& S = r.S;
    EXPECT_EQ(r.used_svd, det <= 0) << "det F = " << det;
    // Measured round-off levels (20000 samples): Newton ||R^T R - I|| <= 7e-16,
    // JacobiSVD's U V^T <= 5.5e-15. The backward error ||R S - F|| of the
    // Newton path grows with the conditioning of F (S = sym(R^T F) inherits
    // the error of R in the small singular directions): <= 5e-16 ||F|| for
    // Gaussian F, <= 2e-14 ||F|| for singular values (1, 1e-3, 1e-6).
    // These 400 samples (printed below): Newton ||R^T R - I|| 5.7e-16,
    // |det R - 1| 4.4e-16, backward error 3.3e-16 ||F|| (Gaussian F),
    // ||S - S^T|| 1.5e-16 ||S||. The Newton-path bounds are about 10x the
    // measured round-off (7e-16 / 5e-16 over 20000 samples), so that FMA
    // or another Eigen version does not break them: 5e-15, and 1.5e-15 for
    // the symmetry.
    const bool ill = k % 4 == 3;
    const double orth_tol = r.used_svd ? 1e-14 : 5e-15;
    const double backward_tol = r.used_svd ? 1e-14 : ill ? 1e-13 : 5e-15;
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), orth_tol);
    EXPECT_NEAR(R.determinant(), 1.0, orth_tol);
    EXPECT_LT((S - S.transpose()).norm(), 1.5e-15 * S.norm());
    EXPECT_LT((R * S - F).norm(), backward_tol * F.norm());
    worst_sym = std::max(worst_sym, (S - S.transpose()).norm() / S.norm());
    if (!r.used_svd) {
      worst_orth = std::max(worst_orth, (R.transpose() * R - Eigen::Matrix3d::Identity()).norm());
      worst_det = std::max(worst_det, std::abs(R.determinant() - 1.0));
      if (!ill) worst_backward = std::max(worst_backward, (R * S - F).norm() / F.norm());
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(S);
    const Eigen::Vector3d ev = eig.eigenvalues();  // increasing
    // Independent reference: the eigenvalues of S are the singular values,
    // the smallest one negated when det F < 0.
    Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3d>(F).singularValues().reverse();
    if (det < 0) sv(0) = -sv(0);
    EXPECT_LT((ev - sv).norm(), 1e-14 * F.norm());
    if (det > 0) {
      ++polar;
      EXPECT_GT(ev(0), 0.0);  // S positive definite
      // The polar factor is unique: compare with U V^T from an SVD.
      Eigen::JacobiSVD<Eigen::Matrix3d> s(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
      const Eigen::Matrix3d Rs = s.matrixU() * s.matrixV().transpose();
      const double kappa = s.singularValues()(0) / s.singularValues()(2);
      // (the reference itself is only orthogonal to ~5e-15; the polar factor
      // is conditioned like 1 / (s_2 + s_3) <= kappa)
      EXPECT_LT((R - Rs).norm(), 1e-14 * kappa) << "kappa " << kappa;
    } else {
      ++svd;
      EXPECT_LT(ev(0), 0.0);  // inverted: one negative eigenvalue
      EXPECT_GT(ev(1), 0.0);
      // A negative threshold never lets Newton return a reflection.
      const bbfem::Rotation n = bbfem::rotation_of(F, -10.0);
      EXPECT_TRUE(n.used_svd);
      EXPECT_NEAR(n.R.determinant(), 1.0, orth_tol);
    }
  }
  std::printf("Newton path: ||R^T R - I|| <= %.2e, |det R - 1| <= %.2e, ||R S - F|| / ||F|| <= %.2e "
              "(Gaussian F); ||S - S^T|| / ||S|| <= %.2e\n", worst_orth, worst_det, worst_backward, worst_sym);
  EXPECT_GT(polar, 100);
  EXPECT_GT(svd, 100);

  // Threshold > 0: SVD below it, and there it gives the same (polar) R.
  for (int k = 0; k < 50; ++k) {
    Eigen::Matrix3d F = random_rotation(rng) * Eigen::Vector3d(1.3, 0.8, 0.05).asDiagonal() *
                        random_rotation(rng);
    const bbfem::Rotation a = bbfem::rotation_of(F, 0.1), b = bbfem::rotation_of(F, 0.0);
    EXPECT_TRUE(a.used_svd);
    EXPECT_FALSE(b.used_svd);
    EXPECT_LT((a.R - b.R).norm(), 1e-13);
    EXPECT_LT((a.S - b.S).norm(), 1e-13);
  }
}

TEST(Corotation, RigidMotionHasNoForceNorEnergy) {
  std::mt19937 rng(2);
  std::vector<Eigen::Matrix3d> rotations;
  for (int k = 0; k < 20; ++k) rotations.push_back(large_rotation(rng));
  // Exactly 90 and 180 degrees about the coordinate axes (exact entries)
  // and about random axes.
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    Eigen::Matrix3d R90 = Eigen::Matrix3d::Zero(), R180 = Eigen::Matrix3d::Zero();
    R90(a, a) = 1, R90(b, c) = -1, R90(c, b) = 1;
    R180(a, a) = 1, R180(b, b) = -1, R180(c, c) = -1;
    rotations.push_back(R90);
    rotations.push_back(R180);
  }
  const double pi = std::acos(-1.0);
  for (int k = 0; k < 4; ++k) {
    rotations.push_back(Eigen::AngleAxisd(pi / 2, random_vector(rng).normalized()).toRotationMatrix());
    rotations.push_back(Eigen::AngleAxisd(pi, random_vector(rng).normalized()).toRotationMatrix());
  }
  auto check = [&](auto e) {
    constexpr int N = std::decay_t<decltype(e.X)>::RowsAtCompileTime / 3;
    for (std::size_t r = 0; r < rotations.size(); ++r) {
      const Eigen::Matrix3d& Q = rotations[r];
      // Translations of the element's size, and far away (1e3 sizes).
      const Eigen::Vector3d t = (r % 2 ? 1e3 : 1.0) * random_vector(rng);
      const NodeVector<N> x = rigid_motion<N>(e.X, Q, t);
      const double scale = e.K0.norm() * std::max(e.X.norm(), x.norm());
      CorotationInfo info;
      const NodeVector<N> f = force<N>(e, x, CorotationOptions{}, &info);
      EXPECT_FALSE(info.used_svd);
      // Measured <= 1.4e-16 relative (and E <= 1.3e-32): u is measured from
      // the corner centroids, so it stays at round-off size eps |x| instead
      // of carrying the translation through K0's inexact null space.
      EXPECT_LT(f.norm(), 1e-14 * scale);
      const double E = bbfem::corotational_energy<N>(e.K0, e.X, x, e.G, 0.0);
      EXPECT_LT(std::abs(E), 1e-29 * scale * std::max(e.X.norm(), x.norm()));
      // The ghost force of the linear model is of order one.
      const NodeVector<N> linear = e.K0 * (x - e.X);
      EXPECT_GT(linear.norm(), 1e-2 * e.K0.norm() * e.size);
      EXPECT_GT(linear.norm(), 1e10 * f.norm());
    }
  };
  for (int k = 0; k < 3; ++k) {
    check(random_element<4>(rng));
    check(random_element<10>(rng));
  }
}

TEST(Corotation, ForceIsRotationEquivariant) {
  std::mt19937 rng(3);
  auto check = [&](auto e) {
    constexpr int N = std::decay_t<decltype(e.X)>::RowsAtCompileTime / 3;
    const NodeVector<N> x = deformed<N>(rng, e, 0.2, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
    const Eigen::Matrix3d Q = large_rotation(rng);
    const Eigen::Vector3d t = random_vector(rng);
    const NodeVector<N> f = force<N>(e, x, {});
    const NodeVector<N> g = force<N>(e, rigid_motion<N>(x, Q, t), {});
    NodeVector<N> Qf;
    for (int i = 0; i < N; ++i) Qf.template segment<3>(3 * i) = Q * f.template segment<3>(3 * i);
    EXPECT_LT(rel_diff(g, Qf), 1e-13);
  };
  for (int k = 0; k < 5; ++k) {
    check(random_element<4>(rng));
    check(random_element<10>(rng));
  }
}

template <int N>
void check_tangents_against_fd(std::mt19937& rng, bool inverted, const CorotationOptions& o, double* worst_exact,
                               double* best_warped) {
  const Element<N> e = random_element<N>(rng);
  NodeVector<N> x;
  if (!inverted) {
    do {  // large rotation + stretch, not inverted (det F well above 0)
      const double delta = uniform(rng, 0.1, 0.3);
      const Eigen::Matrix3d Q = large_rotation(rng);
      x = deformed<N>(rng, e, delta, Q, random_vector(rng));
    } while (corner_F(e, x).determinant() < 0.2);
  } else {
    // Push corner 3 through the opposite face: to a fraction alpha of its
    // height on the other side (alpha != 1: the exact mirror image is the
    // singular case s_i + s_j = 0), then perturb and move rigidly.
    const Eigen::Vector3d n =
        (e.corners.col(1) - e.corners.col(0)).cross(e.corners.col(2) - e.corners.col(0)).normalized();
    const double height = n.dot(e.corners.col(3) - e.corners.col(0));
    do {  // det F = -alpha before the perturbation; keep it well below 0
      const double alpha = uniform(rng, 0.3, 0.6);
      Mat34 c = e.corners;
      c.col(3) -= (1 + alpha) * height * n;
      NodeVector<N> y = rest_nodes<N>(c);
      y += 0.05 * e.size * random_field<N>(rng) / std::sqrt(3.0);
      const Eigen::Matrix3d Q = large_rotation(rng);
      x = rigid_motion<N>(y, Q, random_vector(rng));
    } while (corner_F(e, x).determinant() > -0.15);
  }
  const double det = corner_F(e, x).determinant();
  if (inverted) {
    ASSERT_LT(det, -0.1);
  } else {
    ASSERT_GT(det, 0.1);
  }
  CorotationInfo iw, ie;
  const NodeMatrix<N> Kw = tangent<N>(e, x, o, false, &iw);
  const NodeMatrix<N> Ke = tangent<N>(e, x, o, true, &ie);
  EXPECT_EQ(ie.used_svd, inverted);
  EXPECT_FALSE(ie.rotation_singular);
  const NodeMatrix<N> Kfd = fd_tangent<N>(e, x, o);
  const double err_exact = rel_diff(Ke, Kfd), err_warped = rel_diff(Kw, Kfd);
  EXPECT_LT(err_exact, 1e-6) << "N=" << N << (inverted ? " inverted" : "") << " det F " << det;
  EXPECT_GT(err_warped, 1e-2) << "N=" << N << (inverted ? " inverted" : "");
  EXPECT_GT(err_warped, 1e4 * err_exact);
  *worst_exact = std::max(*worst_exact, err_exact);
  *best_warped = std::min(*best_warped, err_warped);
  if (o.force == bbfem::CorotationForce::paper) {
    // The paper force's exact tangent only differs from the warped one in
    // the corner columns.
    EXPECT_EQ((Ke.rightCols(3 * N - 12) - Kw.rightCols(3 * N - 12)).norm(), 0.0);
  }
  if (N == 4 || o.force == bbfem::CorotationForce::consistent) {
    // f = dE/dx (the consistent force; the paper force for P1, isotropic),
    // so its Jacobian is a Hessian: symmetric.
    EXPECT_LT((Ke - Ke.transpose()).norm(), 1e-13 * Ke.norm());
  }
}

TEST(Corotation, TangentsAgainstFiniteDifferences) {
  std::mt19937 rng(4);
  for (const CorotationOptions& o : {CorotationOptions{}, paper_options()})
    for (const bool inverted : {false, true}) {
      double w4 = 0, b4 = 1e300, w10 = 0, b10 = 1e300;
      for (int k = 0; k < 10; ++k) {
        check_tangents_against_fd<4>(rng, inverted, o, &w4, &b4);
        check_tangents_against_fd<10>(rng, inverted, o, &w10, &b10);
      }
      std::printf("%s force, %s: |K_exact - K_fd|/|K_fd| max N=4 %.2e N=10 %.2e;"
                  " |K_warped - K_fd|/|K_fd| min N=4 %.2e N=10 %.2e\n",
                  o.force == bbfem::CorotationForce::paper ? "paper" : "consistent",
                  inverted ? "inverted" : "deformed", w4, w10, b4, b10);
    }
}

TEST(Corotation, ExactEqualsWarpedAtRestAndRigidMotion) {
  std::mt19937 rng(5);
  auto check = [&](auto e) {
    constexpr int N = std::decay_t<decltype(e.X)>::RowsAtCompileTime / 3;
    for (int k = 0; k < 3; ++k) {
      NodeVector<N> x = e.X;
      if (k > 0) {
        const Eigen::Matrix3d Q = large_rotation(rng);
        x = rigid_motion<N>(e.X, Q, random_vector(rng));
      }
      const NodeMatrix<N> Kw = tangent<N>(e, x, {}, false);
      const NodeMatrix<N> Ke = tangent<N>(e, x, {}, true);
      EXPECT_LT((Ke - Kw).norm(), 1e-14 * Kw.norm());
      if (k == 0) {
        EXPECT_LT((Kw - e.K0).norm(), 1e-14 * e.K0.norm());
      }
    }
    // ... while a deformed element tells them apart.
    const NodeVector<N> x = deformed<N>(rng, e, 0.2, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
    EXPECT_GT((tangent<N>(e, x, {}, true) - tangent<N>(e, x, {}, false)).norm(), 1e-3 * e.K0.norm());
  };
  for (int k = 0; k < 3; ++k) {
    check(random_element<4>(rng));
    check(random_element<10>(rng));
  }
}

TEST(Corotation, ForceIsEnergyGradientForP1) {
  std::mt19937 rng(6);
  for (int k = 0; k < 20; ++k) {
    const Element<4> e = random_element<4>(rng);
    const bool inverted = k % 2 == 1;
    NodeVector<4> x;
    do {
      const Eigen::Matrix3d Q = large_rotation(rng);
      x = deformed<4>(rng, e, 0.3, Q, random_vector(rng));
    } while (corner_F(e, x).determinant() < 0.2);
    if (inverted) {  // corner 3 through the opposite face, not mirrored
      Mat34 c = e.corners;
      const Eigen::Vector3d n =
          (c.col(1) - c.col(0)).cross(c.col(2) - c.col(0)).normalized();
      c.col(3) -= 1.4 * n.dot(c.col(3) - c.col(0)) * n;
      const Eigen::Matrix3d Q = large_rotation(rng);
      x = rigid_motion<4>(rest_nodes<4>(c), Q, random_vector(rng));
    }
    CorotationInfo info;
    const NodeVector<4> f = force<4>(e, x, {}, &info);
    EXPECT_EQ(info.used_svd, inverted);
    EXPECT_LT(rel_diff(fd_energy_gradient<4>(e, x, 0.0), f), 1e-8);
  }
}

TEST(Corotation, PaperForceVersusEnergyGradientForP2IsSecondOrder) {
  // For P2 the rotation comes from the corners only, so the paper force
  // f = R K0 (R^T x - X) is not dE/dx; the
  // difference is -W^T tau with the torque tau = sum_i u_i x (K0 u)_i of
  // the corotated forces: O(delta^2) for a deformation of size delta, i.e.
  // 100x smaller when delta is 10x smaller (first order relative to f).
  std::mt19937 rng(7);
  for (int k = 0; k < 5; ++k) {
    const Element<10> e = random_element<10>(rng);
    const NodeVector<10> d = random_field<10>(rng) / std::sqrt(3.0);
    const Eigen::Matrix3d Q = large_rotation(rng);
    const Eigen::Vector3d t = random_vector(rng);
    double previous = 0, previous_rel = 0;
    for (const double delta : {1e-1, 1e-2, 1e-3}) {
      const NodeVector<10> x = rigid_motion<10>(NodeVector<10>(e.X + delta * e.size * d), Q, t);
      const NodeVector<10> f = force<10>(e, x, paper_options());
      const double diff = (fd_energy_gradient<10>(e, x, 0.0) - f).norm();
      const double rel = diff / f.norm();
      std::printf("P2 element %d, delta %.0e: |dE/dx - f| / |f| = %.3e\n", k, delta, rel);
      if (delta == 1e-2) {  // 1e-1 -> 1e-2: higher-order terms still visible
        EXPECT_GT(previous / diff, 50.0);
        EXPECT_LT(previous / diff, 200.0);
      }
      if (delta == 1e-3) {  // asymptotic: 100x in absolute, 10x relative to |f|
        EXPECT_GT(previous / diff, 80.0);
        EXPECT_LT(previous / diff, 125.0);
        EXPECT_GT(previous_rel / rel, 8.0);
        EXPECT_LT(previous_rel / rel, 12.5);
      }
      if (delta == 1e-1) {
        EXPECT_GT(rel, 1e-4);  // really nonzero
      }
      previous = diff;
      previous_rel = rel;
    }
  }
}

TEST(Corotation, PaperForceMismatchIsTheTorqueTerm) {
  // dE/dx_j - f_j = -w_j . tau with dR/dx_j = R [w_j]x (corner DOFs only;
  // zero on edge DOFs) and tau = sum_i u_i x (K0 u)_i, u = R^T x - X.
  // Here w_j comes from central differences of rotation_of, independently
  // of the tangent code.
  std::mt19937 rng(10);
  for (int k = 0; k < 5; ++k) {
    const Element<10> e = random_element<10>(rng);
    const Eigen::Matrix3d Q = large_rotation(rng);
    const NodeVector<10> x = deformed<10>(rng, e, 0.1, Q, random_vector(rng));
    auto rotation = [&](const NodeVector<10>& y) { return bbfem::rotation_of(corner_F(e, y), 0.0).R; };
    const Eigen::Matrix3d R = rotation(x);
    NodeVector<10> u;
    for (int i = 0; i < 10; ++i)
      u.segment<3>(3 * i) = R.transpose() * x.segment<3>(3 * i) - e.X.segment<3>(3 * i);
    const NodeVector<10> y = e.K0 * u;
    Eigen::Vector3d tau = Eigen::Vector3d::Zero();
    for (int i = 0; i < 10; ++i) tau += u.segment<3>(3 * i).cross(y.segment<3>(3 * i));
    NodeVector<10> predicted = NodeVector<10>::Zero();
    const double step = 1e-6 * e.size;
    for (int j = 0; j < 12; ++j) {
      NodeVector<10> xp = x, xm = x;
      xp(j) += step;
      xm(j) -= step;
      const Eigen::Matrix3d W = R.transpose() * (rotation(xp) - rotation(xm)) / (2 * step);
      predicted(j) = -Eigen::Vector3d(W(2, 1), W(0, 2), W(1, 0)).dot(tau);
    }
    const NodeVector<10> mismatch = fd_energy_gradient<10>(e, x, 0.0) - force<10>(e, x, paper_options());
    EXPECT_GT(mismatch.norm(), 1e-3 * force<10>(e, x, paper_options()).norm());
    EXPECT_LT((mismatch - predicted).norm(), 1e-6 * mismatch.norm());
  }
}

TEST(Corotation, FlattenedDegenerateAndMirroredElements) {
  std::mt19937 rng(8);
  // Flattened: det F = 0.02 < threshold 0.1, so the SVD path is used.
  auto flattened = [&](auto e) {
    constexpr int N = std::decay_t<decltype(e.X)>::RowsAtCompileTime / 3;
    const Eigen::Matrix3d Q1 = random_rotation(rng), Q2 = random_rotation(rng);
    const Eigen::Matrix3d A = Q1 * Eigen::Vector3d(1.0, 1.0, 0.02).asDiagonal() * Q2;
    NodeVector<N> x;
    for (int i = 0; i < N; ++i) x.template segment<3>(3 * i) = A * e.X.template segment<3>(3 * i);
    x.template tail<3 * N - 12>() += 0.02 * e.size * random_field<N>(rng).template tail<3 * N - 12>();
    CorotationOptions o;
    o.inversion_threshold = 0.1;
    CorotationInfo info;
    const NodeMatrix<N> Ke = tangent<N>(e, x, o, true, &info);
    const NodeMatrix<N> Kw = tangent<N>(e, x, o, false);
    const NodeVector<N> f = force<N>(e, x, o);
    EXPECT_TRUE(info.used_svd);
    EXPECT_NEAR(info.det_F, 0.02, 1e-12);
    EXPECT_FALSE(info.rotation_singular);
    EXPECT_TRUE(f.allFinite() && Ke.allFinite() && Kw.allFinite());
    // Smooth there (s = 1, 1, 0.02): the exact tangent still matches FD.
    EXPECT_LT(rel_diff(Ke, fd_tangent<N>(e, x, o)), 1e-6);
  };
  for (int k = 0; k < 3; ++k) {
    flattened(random_element<4>(rng));
    flattened(random_element<10>(rng));
  }

  // Unit reference tet for exact F.
  Mat34 unit;
  unit << 0, 1, 0, 0,  //
      0, 0, 1, 0,      //
      0, 0, 0, 1;
  auto element_on = [&](auto tag) {
    constexpr int N = decltype(tag)::value;
    Element<N> e;
    e.corners = unit;
    e.G = barycentric_gradients(unit);
    e.X = rest_nodes<N>(unit);
    e.K0 = linear_stiffness<N>(unit, 0.6, 0.4);
    e.size = std::sqrt(2.0);
    return e;
  };
  auto mapped = [](auto e, const Eigen::Matrix3d& A) {
    constexpr int N = std::decay_t<decltype(e.X)>::RowsAtCompileTime / 3;
    NodeVector<N> x;
    for (int i = 0; i < N; ++i) x.template segment<3>(3 * i) = A * e.X.template segment<3>(3 * i);
    return x;
  };
  Eigen::Matrix3d R90;  // exact 90 degrees about z
  R90 << 0, -1, 0, 1, 0, 0, 0, 0, 1;

  auto degenerate = [&](auto tag) {
    constexpr int N = decltype(tag)::value;
    const Element<N> e = element_on(tag);
    for (const double threshold : {0.0, 0.1}) {
      CorotationOptions o;
      o.inversion_threshold = threshold;
      // One singular value exactly 0: F = R90 diag(2, 1, 0).
      {
        const Eigen::Matrix3d A = R90 * Eigen::Vector3d(2, 1, 0).asDiagonal();
        const NodeVector<N> x = mapped(e, A);
        ASSERT_EQ(corner_F(e, x), A);
        CorotationInfo info;
        const NodeMatrix<N> Ke = tangent<N>(e, x, o, true, &info);
        const NodeVector<N> f = force<N>(e, x, o);
        EXPECT_EQ(info.det_F, 0.0);
        EXPECT_TRUE(info.used_svd);
        EXPECT_FALSE(info.rotation_singular);  // pair sums 1, 2, 3
        EXPECT_TRUE(f.allFinite() && Ke.allFinite());
        const bbfem::Rotation r = bbfem::rotation_of(A, threshold);
        std::printf("N = %d, threshold %g, F = R90 diag(2, 1, 0): ||R - R90|| %.2e, ||R S - F|| %.2e\n", N,
                    threshold, (r.R - R90).norm(), (r.R * r.S - A).norm());
        // Measured 0 and 0 (exact: every entry is representable); bound 4e-15
        // (about 16 eps of these O(1) matrices) for FMA or another Eigen.
        EXPECT_LT((r.R - R90).norm(), 4e-15);
        EXPECT_LT((r.R * r.S - A).norm(), 4e-15);
        // R stays smooth through det F = 0 (the sign fix keeps it
        // continuous while s_2 + s_3 != 0), even where the FD stencil
        // switches between Newton and the SVD (threshold 0).
        EXPECT_LT(rel_diff(Ke, fd_tangent<N>(e, x, o)), 1e-6) << "threshold " << threshold;
      }
      // Two singular values 0 (collapsed onto a line): pair sum 0.
      {
        const NodeVector<N> x = mapped(e, R90 * Eigen::Vector3d(1.5, 0, 0).asDiagonal());
        CorotationInfo info;
        const NodeMatrix<N> Ke = tangent<N>(e, x, o, true, &info);
        const NodeVector<N> f = force<N>(e, x, o);
        EXPECT_TRUE(info.used_svd);
        EXPECT_TRUE(info.rotation_singular);
        EXPECT_TRUE(f.allFinite() && Ke.allFinite());
        EXPECT_EQ(Ke, tangent<N>(e, x, o, false));
      }
      // Everything collapsed to a point: F = 0.
      {
        const NodeVector<N> x = mapped(e, Eigen::Matrix3d::Zero());
        CorotationInfo info;
        const NodeMatrix<N> Ke = tangent<N>(e, x, o, true, &info);
        const NodeVector<N> f = force<N>(e, x, o);
        EXPECT_TRUE(info.rotation_singular);
        EXPECT_TRUE(f.allFinite() && Ke.allFinite());
      }
      // Mirror image F = R90 diag(1, 1, -1): S has eigenvalues (1, 1, -1)
      // after the fix, so s_i + s_j = 0 and R is not differentiable.
      {
        const Eigen::Matrix3d A = R90 * Eigen::Vector3d(1, 1, -1).asDiagonal();
        const NodeVector<N> x = mapped(e, A);
        CorotationInfo info;
        const NodeMatrix<N> Ke = tangent<N>(e, x, o, true, &info);
        const NodeVector<N> f = force<N>(e, x, o);
        EXPECT_TRUE(info.used_svd);
        EXPECT_EQ(info.det_F, -1.0);
        EXPECT_TRUE(info.rotation_singular);
        EXPECT_TRUE(f.allFinite() && Ke.allFinite());
        EXPECT_EQ(Ke, tangent<N>(e, x, o, false));
        const bbfem::Rotation r = bbfem::rotation_of(A, threshold);
        std::printf("N = %d, threshold %g, F = R90 diag(1, 1, -1): |det R - 1| %.2e, ||R S - F|| %.2e, "
                    "|tr S - 1| %.2e\n", N, threshold, std::abs(r.R.determinant() - 1.0), (r.R * r.S - A).norm(),
                    std::abs(r.S.trace() - 1.0));
        // Measured 0, 0, 0 (exact); bounds 4e-15 (about 16 eps), as above.
        EXPECT_NEAR(r.R.determinant(), 1.0, 4e-15);
        EXPECT_LT((r.R * r.S - A).norm(), 4e-15);
        EXPECT_NEAR(r.S.trace(), 1.0, 4e-15);
      }
      // Nearly mirrored (s = 1, 1, -(1 - 1e-10)): ill-conditioned, fallback;
      // with singular_limit 0 the exact tangent is computed (finite, huge).
      {
        const Eigen::Matrix3d A = R90 * Eigen::Vector3d(1, 1, -(1 - 1e-10)).asDiagonal();
        const NodeVector<N> x = mapped(e, A);
        CorotationInfo info;
        tangent<N>(e, x, o, true, &info);
        EXPECT_TRUE(info.rotation_singular);
        CorotationOptions loose = o;
        loose.singular_limit = 0;
        const NodeMatrix<N> Ke = tangent<N>(e, x, loose, true, &info);
        EXPECT_FALSE(info.rotation_singular);
        EXPECT_TRUE(Ke.allFinite());
      }
    }
  };
  degenerate(std::integral_constant<int, 4>{});
  degenerate(std::integral_constant<int, 10>{});
}

/// A random deformed state of e: rest, rotated, deformed, or inverted.
template <int N>
NodeVector<N> random_state(std::mt19937& rng, const Element<N>& e, int kind) {
  switch (kind) {
    case 0: return e.X;
    case 1: return rigid_motion<N>(e.X, large_rotation(rng), random_vector(rng));
    case 2: {
      NodeVector<N> x;
      do {
        x = deformed<N>(rng, e, uniform(rng, 0.05, 0.3), large_rotation(rng), random_vector(rng));
      } while (corner_F(e, x).determinant() < 0.2);
      return x;
    }
    default: {  // corner 3 pushed through the opposite face (not mirrored)
      const Eigen::Vector3d n =
          (e.corners.col(1) - e.corners.col(0)).cross(e.corners.col(2) - e.corners.col(0)).normalized();
      const double height = n.dot(e.corners.col(3) - e.corners.col(0));
      NodeVector<N> x;
      do {
        Mat34 c = e.corners;
        c.col(3) -= (1 + uniform(rng, 0.3, 0.6)) * height * n;
        NodeVector<N> y = rest_nodes<N>(c);
        y += 0.05 * e.size * random_field<N>(rng) / std::sqrt(3.0);
        x = rigid_motion<N>(y, large_rotation(rng), random_vector(rng));
      } while (corner_F(e, x).determinant() > -0.15);
      return x;
    }
  }
}

/// check(element, kind) on `count` random P1 and P2 elements at each state
/// kind in [first_kind, 4) (see random_state).
template <class Check>
void for_random_states(std::mt19937& rng, int count, int first_kind, Check&& check) {
  for (int k = 0; k < count; ++k)
    for (int kind = first_kind; kind < 4; ++kind) {
      check(random_element<4>(rng), kind);
      check(random_element<10>(rng), kind);
    }
}

TEST(Corotation, ConsistentForceIsEnergyGradient) {
  // dE/dx by central differences of E (relative 1e-7) for p = 1, 2 at
  // deformed, rotated and inverted states; the paper force misses it for
  // p = 2 by far more.
  std::mt19937 rng(12);
  double worst4 = 0, worst10 = 0, paper10 = 1e300;
  auto check = [&](auto e, int kind, double* worst) {
    constexpr int N = std::decay_t<decltype(e.X)>::RowsAtCompileTime / 3;
    const NodeVector<N> x = random_state<N>(rng, e, kind);
    CorotationInfo info;
    const NodeVector<N> f = force<N>(e, x, {}, &info);
    EXPECT_FALSE(info.rotation_singular);
    EXPECT_EQ(info.used_svd, kind == 3);
    const NodeVector<N> g = fd_energy_gradient<N>(e, x, 0.0);
    const double err = rel_diff(f, g);
    EXPECT_LT(err, 1e-7) << "N=" << N << " kind " << kind;
    *worst = std::max(*worst, err);
    if (N == 10 && kind >= 2) paper10 = std::min(paper10, rel_diff(force<N>(e, x, paper_options()), g));
  };
  for_random_states(rng, 10, 2, [&](auto e, int kind) {
    check(e, kind, std::decay_t<decltype(e.X)>::RowsAtCompileTime == 12 ? &worst4 : &worst10);
  });
  std::printf("|f - dE/dx_fd| / |dE/dx_fd| max: N=4 %.2e, N=10 %.2e; paper force N=10 min %.2e\n", worst4,
              worst10, paper10);
  EXPECT_GT(paper10, 1e-4);
}

TEST(Corotation, ConsistentHessianAgainstFiniteDifferencesAndSymmetric) {
  // The exact tangent of the consistent force against central differences
  // of that force at rest, rotated, deformed and inverted states; symmetric
  // to round-off; the projected one is the PSD part of it, and the
  // semidefinite one that or the warped tangent.
  std::mt19937 rng(13);
  double worst = 0, worst_sym = 0;
  int semidefinite_warped = 0, semidefinite_projected = 0, semidefinite_kept = 0;
  auto check = [&](auto e, int kind) {
    constexpr int N = std::decay_t<decltype(e.X)>::RowsAtCompileTime / 3;
    const NodeVector<N> x = random_state<N>(rng, e, kind);
    CorotationInfo info;
    const NodeMatrix<N> H = tangent<N>(e, x, {}, true, &info);
    EXPECT_FALSE(info.rotation_singular);
    const NodeMatrix<N> Hfd = fd_tangent<N>(e, x, {});
    const double err = rel_diff(H, Hfd), sym = (H - H.transpose()).norm() / H.norm();
    EXPECT_LT(err, 1e-6) << "N=" << N << " kind " << kind;
    // Measured <= 1e-16; a small multiple so that FMA or another Eigen
    // version stays inside.
    EXPECT_LT(sym, 1e-14) << "N=" << N << " kind " << kind;
    worst = std::max(worst, err);
    worst_sym = std::max(worst_sym, sym);
    // Projected: symmetric positive semidefinite, equal to H where H is.
    CorotationOptions p;
    p.tangent = bbfem::CorotationTangent::projected;
    NodeVector<N> f;
    NodeMatrix<N> Hp;
    bbfem::corotational_force<N>(e.K0, e.X, x, e.G, p, f, &Hp);
    Eigen::SelfAdjointEigenSolver<NodeMatrix<N>> eig(H), eigp(Hp);
    EXPECT_GT(eigp.eigenvalues().minCoeff(), -1e-12 * H.norm());
    if (eig.eigenvalues().minCoeff() >= 0) {
      EXPECT_LT(rel_diff(Hp, H), 1e-12);
    } else {
      const auto neg = eig.eigenvalues().cwiseMin(0.0);
      EXPECT_LT((Hp - H).norm(), 1e-10 * H.norm() + 1.01 * neg.norm());
      EXPECT_GT((Hp - H).norm(), 0.99 * neg.norm());
    }
    // Semidefinite: the warped tangent for an inverted element, else H where
    // H is semidefinite (to the Cholesky test's 1e-12 tr H) and Hp elsewhere.
    p.tangent = bbfem::CorotationTangent::semidefinite;
    NodeMatrix<N> Hs;
    bbfem::corotational_force<N>(e.K0, e.X, x, e.G, p, f, &Hs);
    Eigen::SelfAdjointEigenSolver<NodeMatrix<N>> eigs(Hs);
    const double tr = e.K0.trace();
    EXPECT_GT(eigs.eigenvalues().minCoeff(), -1e-12 * tr) << "N=" << N << " kind " << kind;
    if (kind == 3) {
      EXPECT_EQ(Hs, tangent<N>(e, x, {}, false)) << "N=" << N;
    } else if (eig.eigenvalues().minCoeff() > -0.9e-12 * tr) {
      EXPECT_EQ(Hs, H) << "N=" << N << " kind " << kind;
    } else if (eig.eigenvalues().minCoeff() < -1.1e-12 * tr) {
      EXPECT_EQ(Hs, Hp) << "N=" << N << " kind " << kind;
    }
    ++(kind == 3 ? semidefinite_warped : eig.eigenvalues().minCoeff() < -1.1e-12 * tr ? semidefinite_projected
                                                                                      : semidefinite_kept);
  };
  for_random_states(rng, 6, 0, check);
  std::printf("|H - H_fd| / |H_fd| max %.2e, |H - H^T| / |H| max %.2e\n", worst, worst_sym);
  std::printf("semidefinite: %d warped (inverted), %d projected, %d kept\n", semidefinite_warped,
              semidefinite_projected, semidefinite_kept);
  EXPECT_GT(semidefinite_projected, 0);  // every branch was exercised
  EXPECT_GT(semidefinite_kept, 0);
}

TEST(Corotation, InternalForcesCarryNoNetForceNorTorque) {
  // sum_i f_i = 0 and sum_i x_i x f_i = 0 for the consistent force at random
  // states (the paper force has a net torque for p = 2).
  std::mt19937 rng(14);
  double worst = 0, paper = 1e300;
  auto check = [&](auto e, int kind) {
    constexpr int N = std::decay_t<decltype(e.X)>::RowsAtCompileTime / 3;
    const NodeVector<N> x = random_state<N>(rng, e, kind);
    auto net = [&](const NodeVector<N>& f) {
      Eigen::Vector3d F = Eigen::Vector3d::Zero(), L = Eigen::Vector3d::Zero();
      double scale = 0;
      for (int i = 0; i < N; ++i) {
        F += f.template segment<3>(3 * i);
        L += x.template segment<3>(3 * i).cross(f.template segment<3>(3 * i));
        scale += f.template segment<3>(3 * i).norm() * (1 + x.template segment<3>(3 * i).norm());
      }
      return std::make_pair(F.norm() / scale, L.norm() / scale);
    };
    const auto [F, L] = net(force<N>(e, x, {}));
    EXPECT_LT(F, 1e-14);
    EXPECT_LT(L, 1e-14);
    worst = std::max({worst, F, L});
    if (N == 10) paper = std::min(paper, net(force<N>(e, x, paper_options())).second);
  };
  for_random_states(rng, 10, 2, check);
  std::printf("net force / torque of the consistent force: max %.2e relative; paper force N=10 torque min %.2e\n",
              worst, paper);
  EXPECT_GT(paper, 1e-5);
}

TEST(Corotation, CorotatedStiffnessIsGaussNewtonAndKillsRigidVelocities) {
  // J^T K0 J with J = du/dx by central differences of u; J v = 0 for rigid
  // velocities at any rotation.
  std::mt19937 rng(15);
  auto check = [&](auto e, int kind) {
    constexpr int N = std::decay_t<decltype(e.X)>::RowsAtCompileTime / 3;
    const NodeVector<N> x = random_state<N>(rng, e, kind);
    NodeMatrix<N> Kc;
    const CorotationInfo info = bbfem::corotated_stiffness<N>(e.K0, e.X, x, e.G, {}, Kc);
    EXPECT_FALSE(info.rotation_singular);
    auto u_of = [&](const NodeVector<N>& y) {
      const Eigen::Matrix3d R = bbfem::rotation_of(corner_F(e, y), 0.0).R;
      NodeVector<N> u;
      for (int i = 0; i < N; ++i) u.template segment<3>(3 * i) = R.transpose() * y.template segment<3>(3 * i) - e.X.template segment<3>(3 * i);
      return u;
    };
    NodeMatrix<N> J;
    const double step = 1e-6 * e.size;
    for (int j = 0; j < 3 * N; ++j) {
      NodeVector<N> xp = x, xm = x;
      xp(j) += step;
      xm(j) -= step;
      J.col(j) = (u_of(xp) - u_of(xm)) / (2 * step);
    }
    EXPECT_LT(rel_diff(Kc, NodeMatrix<N>(J.transpose() * e.K0 * J)), 1e-7) << "N=" << N << " kind " << kind;
    const Eigen::Vector3d w = random_vector(rng), t = random_vector(rng);
    NodeVector<N> v;
    for (int i = 0; i < N; ++i) v.template segment<3>(3 * i) = t + w.cross(x.template segment<3>(3 * i));
    EXPECT_LT((Kc * v).norm(), 1e-12 * Kc.norm() * v.norm());
  };
  for_random_states(rng, 4, 0, check);
}

}  // namespace
