// Tests of the element matrices (lib/element.hpp) against independent
// implementations inside the test: quadrature of the Voigt B^T D B form,
// a Lagrange P2 element with the BB-to-Lagrange change of basis, and
// structural properties (symmetry, rigid modes, invariances).
#include <bbfem/fem/element.hpp>

#include "quadrature.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace {

using bbfem::MultiIndex;
using bbfem_test::Corners;
using Grad = Eigen::Matrix<double, 4, 3>;

constexpr double kTol = 1e-12;
constexpr int kRandomTets = 6;

double fact(int n) {
  double r = 1;
  for (int i = 2; i <= n; ++i) r *= i;
  return r;
}

// B_I and its x-gradient from the definition (independent of bbfem).
double bernstein_direct(const MultiIndex& I, const Eigen::Vector4d& l) {
  const int p = I[0] + I[1] + I[2] + I[3];
  double v = fact(p);
  for (int c = 0; c < 4; ++c) v *= std::pow(l[c], I[c]) / fact(I[c]);
  return v;
}

Eigen::Vector3d bernstein_gradient_direct(const MultiIndex& I, const Eigen::Vector4d& l,
                                          const Grad& G) {
  const int p = I[0] + I[1] + I[2] + I[3];
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  for (int c = 0; c < 4; ++c) {
    if (I[c] == 0) continue;
    double d = fact(p) / fact(I[c]) * I[c] * std::pow(l[c], I[c] - 1);
    for (int e = 0; e < 4; ++e)
      if (e != c) d *= std::pow(l[e], I[e]) / fact(I[e]);
    g += d * G.row(c).transpose();
  }
  return g;
}

// All degree-p multi-indices in the library order, rebuilt here from the
// documented rule (support size, then lexicographically descending).
std::vector<MultiIndex> local_order(int p) {
  std::vector<MultiIndex> out;
  for (int s = 1; s <= 4; ++s)
    for (int i = p; i >= 0; --i)
      for (int j = p - i; j >= 0; --j)
        for (int k = p - i - j; k >= 0; --k) {
          const MultiIndex I{i, j, k, p - i - j - k};
          if ((I[0] > 0) + (I[1] > 0) + (I[2] > 0) + (I[3] > 0) == s) out.push_back(I);
        }
  return out;
}

// Isotropic elasticity in Voigt notation with engineering shear strains
// (exx, eyy, ezz, gyz, gxz, gxy).
Eigen::Matrix<double, 6, 6> voigt_d(const bbfem::Lame& m) {
  Eigen::Matrix<double, 6, 6> D = Eigen::Matrix<double, 6, 6>::Zero();
  D.topLeftCorner<3, 3>().setConstant(m.lambda);
  D.topLeftCorner<3, 3>().diagonal().array() += 2 * m.mu;
  D.bottomRightCorner<3, 3>().diagonal().setConstant(m.mu);
  return D;
}

// Strain-displacement block of one shape function with gradient g.
Eigen::Matrix<double, 6, 3> voigt_b(const Eigen::Vector3d& g) {
  Eigen::Matrix<double, 6, 3> B = Eigen::Matrix<double, 6, 3>::Zero();
  B(0, 0) = g.x();
  B(1, 1) = g.y();
  B(2, 2) = g.z();
  B(3, 1) = g.z();
  B(3, 2) = g.y();
  B(4, 0) = g.z();
  B(4, 2) = g.x();
  B(5, 0) = g.y();
  B(5, 1) = g.x();
  return B;
}

// K = int B^T D B for shape functions given by a gradient callback
// grads(lambda) -> vector of gradients, by quadrature.
template <class GradFn>
Eigen::MatrixXd voigt_stiffness(const Corners& x, const bbfem::Lame& m, int n, GradFn grads) {
  const Eigen::Matrix<double, 6, 6> D = voigt_d(m);
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(3 * n, 3 * n);
  for (const auto& q : bbfem_test::physical_rule(x)) {
    const Eigen::Vector4d l = bbfem_test::barycentric(x, q.x);
    const std::vector<Eigen::Vector3d> g = grads(l);
    Eigen::MatrixXd B(6, 3 * n);
    for (int i = 0; i < n; ++i) B.middleCols<3>(3 * i) = voigt_b(g[i]);
    K += q.weight * B.transpose() * D * B;
  }
  return K;
}

// Direct quadrature of the stiffness in the BB basis of degree p.
Eigen::MatrixXd bb_voigt_stiffness(const Corners& x, const bbfem::Lame& m, int p) {
  const Grad G = bbfem_test::barycentric_gradients(x);
  const auto idx = local_order(p);
  return voigt_stiffness(x, m, static_cast<int>(idx.size()), [&](const Eigen::Vector4d& l) {
    std::vector<Eigen::Vector3d> g;
    for (const MultiIndex& I : idx) g.push_back(bernstein_gradient_direct(I, l, G));
    return g;
  });
}

const int kEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

// Standard P2 Lagrange element: nodes = corners, then edge midpoints
// (01, 02, 03, 12, 13, 23); N_c = l_c (2 l_c - 1), N_ij = 4 l_i l_j.
Eigen::MatrixXd lagrange_p2_stiffness(const Corners& x, const bbfem::Lame& m) {
  const Grad G = bbfem_test::barycentric_gradients(x);
  return voigt_stiffness(x, m, 10, [&](const Eigen::Vector4d& l) {
    std::vector<Eigen::Vector3d> g;
    for (int c = 0; c < 4; ++c) g.push_back((4 * l[c] - 1) * G.row(c).transpose());
    for (const auto& e : kEdges) {
      const int i = e[0], j = e[1];
      g.push_back(4 * (l[j] * G.row(i) + l[i] * G.row(j)).transpose());
    }
    return g;
  });
}

// T(n, I) = B_I at Lagrange node n, so that u_Lagrange = T u_BB.
Eigen::MatrixXd bb_to_lagrange_p2() {
  std::vector<Eigen::Vector4d> nodes;
  for (int c = 0; c < 4; ++c) nodes.push_back(Eigen::Vector4d::Unit(c));
  for (const auto& e : kEdges)
    nodes.push_back(0.5 * (Eigen::Vector4d::Unit(e[0]) + Eigen::Vector4d::Unit(e[1])));
  const auto idx = local_order(2);
  Eigen::MatrixXd T(10, 10);
  for (int n = 0; n < 10; ++n)
    for (int i = 0; i < 10; ++i) T(n, i) = bernstein_direct(idx[i], nodes[n]);
  return T;
}

// kron(T, I_3): node-wise change of basis applied to each component.
Eigen::MatrixXd expand3(const Eigen::MatrixXd& T) {
  Eigen::MatrixXd T3 = Eigen::MatrixXd::Zero(3 * T.rows(), 3 * T.cols());
  for (Eigen::Index i = 0; i < T.rows(); ++i)
    for (Eigen::Index j = 0; j < T.cols(); ++j)
      T3.block<3, 3>(3 * i, 3 * j) = T(i, j) * Eigen::Matrix3d::Identity();
  return T3;
}

double max_abs(const Eigen::MatrixXd& A) { return A.cwiseAbs().maxCoeff(); }

double rel_diff(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  return (A - B).cwiseAbs().maxCoeff() / std::max(max_abs(A), max_abs(B));
}

bbfem::Lame random_lame(std::mt19937& rng) {
  std::uniform_real_distribution<double> E(0.5, 5.0), nu(0.05, 0.45);
  return bbfem::lame_from_young_poisson(E(rng), nu(rng));
}

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  Eigen::Matrix3d A;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) A(i, j) = n(rng);
  Eigen::Matrix3d Q = Eigen::HouseholderQR<Eigen::Matrix3d>(A).householderQ();
  if (Q.determinant() < 0) Q.col(0) *= -1;
  return Q;
}

// kron(I_n, Q)
Eigen::MatrixXd block_diag(int n, const Eigen::Matrix3d& Q) {
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(3 * n, 3 * n);
  for (int i = 0; i < n; ++i) R.block<3, 3>(3 * i, 3 * i) = Q;
  return R;
}

// ---------------------------------------------------------------------------
TEST(Element, GeometryMatchesIndependentComputation) {
  std::mt19937 rng(21);
  for (int t = 0; t < kRandomTets; ++t) {
    const Corners x = bbfem_test::random_tet(rng);
    const bbfem::ElementGeometry g = bbfem::element_geometry(x);
    const double V = bbfem_test::tet_volume(x);
    EXPECT_NEAR(g.volume, V, kTol * V);
    const Grad G = bbfem_test::barycentric_gradients(x);
    EXPECT_LE(rel_diff(g.grad_lambda, G), kTol);
    // grad lambda_c . (x_d - x_0) = delta_cd - delta_c0, rows sum to zero.
    for (int c = 0; c < 4; ++c)
      for (int d = 1; d < 4; ++d) {
        const double v = g.grad_lambda.row(c).dot(x.col(d) - x.col(0));
        EXPECT_NEAR(v, (c == d) - (c == 0), kTol);
      }
    EXPECT_LE(g.grad_lambda.colwise().sum().norm(), kTol * g.grad_lambda.norm());
  }
}

// 12. Lamé parameters.
TEST(Element, LameFromYoungPoisson) {
  {
    const bbfem::Lame m = bbfem::lame_from_young_poisson(1.0, 0.25);
    EXPECT_NEAR(m.lambda, 0.4, 1e-15);
    EXPECT_NEAR(m.mu, 0.4, 1e-15);
  }
  {
    const double E = 210e9, nu = 0.3;
    const bbfem::Lame m = bbfem::lame_from_young_poisson(E, nu);
    EXPECT_NEAR(m.lambda, E * nu / ((1 + nu) * (1 - 2 * nu)), 1e-14 * E);
    EXPECT_NEAR(m.lambda, 121.15384615384615e9, 1e-12 * E);
    EXPECT_NEAR(m.mu, 80.76923076923077e9, 1e-12 * E);
    // Inverse relations: E = mu (3 lambda + 2 mu) / (lambda + mu),
    // nu = lambda / (2 (lambda + mu)), bulk = lambda + 2 mu / 3 = E / (3 (1 - 2 nu)).
    EXPECT_NEAR(m.mu * (3 * m.lambda + 2 * m.mu) / (m.lambda + m.mu), E, 1e-12 * E);
    EXPECT_NEAR(m.lambda / (2 * (m.lambda + m.mu)), nu, 1e-14);
    EXPECT_NEAR(m.lambda + 2 * m.mu / 3, E / (3 * (1 - 2 * nu)), 1e-12 * E);
  }
  {
    const bbfem::Lame m = bbfem::lame_from_young_poisson(3.0, 0.0);
    EXPECT_EQ(m.lambda, 0.0);
    EXPECT_NEAR(m.mu, 1.5, 1e-15);
  }
}

// 8. Stiffness against independent quadrature.
TEST(Element, StiffnessP1MatchesVoigtQuadrature) {
  std::mt19937 rng(22);
  for (int t = 0; t < kRandomTets; ++t) {
    const Corners x = bbfem_test::random_tet(rng);
    const bbfem::Lame m = random_lame(rng);
    const Eigen::MatrixXd K = bbfem::stiffness_matrix<1>(bbfem::element_geometry(x), m);
    // P1 Lagrange = P1 Bernstein (N_c = lambda_c): no change of basis.
    const Grad G = bbfem_test::barycentric_gradients(x);
    const Eigen::MatrixXd KL = voigt_stiffness(x, m, 4, [&](const Eigen::Vector4d&) {
      std::vector<Eigen::Vector3d> g;
      for (int c = 0; c < 4; ++c) g.push_back(G.row(c).transpose());
      return g;
    });
    EXPECT_LE(rel_diff(K, KL), kTol) << "tet " << t;
  }
}

TEST(Element, StiffnessP2MatchesLagrangeP2WithChangeOfBasis) {
  std::mt19937 rng(23);
  const Eigen::MatrixXd T3 = expand3(bb_to_lagrange_p2());
  for (int t = 0; t < kRandomTets; ++t) {
    const Corners x = bbfem_test::random_tet(rng);
    const bbfem::Lame m = random_lame(rng);
    const Eigen::MatrixXd K = bbfem::stiffness_matrix<2>(bbfem::element_geometry(x), m);
    const Eigen::MatrixXd KL = lagrange_p2_stiffness(x, m);
    const Eigen::MatrixXd KB = T3.transpose() * KL * T3;
    EXPECT_LE(rel_diff(K, KB), kTol) << "tet " << t;
    // And against direct quadrature in the BB basis.
    EXPECT_LE(rel_diff(K, bb_voigt_stiffness(x, m, 2)), kTol) << "tet " << t;
  }
}

TEST(Element, StiffnessP3MatchesBBQuadrature) {
  std::mt19937 rng(24);
  for (int t = 0; t < kRandomTets; ++t) {
    const Corners x = bbfem_test::random_tet(rng);
    const bbfem::Lame m = random_lame(rng);
    const Eigen::MatrixXd K = bbfem::stiffness_matrix<3>(bbfem::element_geometry(x), m);
    EXPECT_LE(rel_diff(K, bb_voigt_stiffness(x, m, 3)), kTol) << "tet " << t;
  }
}

// 9. Symmetry, semi-definiteness, rigid-body null space.
template <int P>
void check_stiffness_structure(std::uint32_t seed) {
  constexpr int N = bbfem::kNodes<P>;
  std::mt19937 rng(seed);
  const auto idx = local_order(P);
  for (int t = 0; t < kRandomTets; ++t) {
    const Corners x = bbfem_test::random_tet(rng);
    const bbfem::Lame m = random_lame(rng);
    const Eigen::MatrixXd K = bbfem::stiffness_matrix<P>(bbfem::element_geometry(x), m);
    ASSERT_EQ(K.rows(), 3 * N);
    const double kmax = max_abs(K);
    EXPECT_LE(max_abs(K - K.transpose()), kTol * kmax) << "P=" << P;

    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (K + K.transpose()));
    ASSERT_EQ(es.info(), Eigen::Success);
    const Eigen::VectorXd ev = es.eigenvalues();  // ascending
    const double emax = ev[3 * N - 1];
    EXPECT_GT(emax, 0);
    for (int i = 0; i < 6; ++i) EXPECT_LT(std::abs(ev[i]), 1e-10 * emax) << "P=" << P << " i=" << i;
    for (int i = 6; i < 3 * N; ++i) EXPECT_GT(ev[i], 1e-7 * emax) << "P=" << P << " i=" << i;

    // Rigid modes at the rest control points (domain points, computed here).
    std::vector<Eigen::Vector3d> X;
    for (const MultiIndex& I : idx) {
      Eigen::Vector3d xi = Eigen::Vector3d::Zero();
      for (int c = 0; c < 4; ++c) xi += (double(I[c]) / P) * x.col(c);
      X.push_back(xi);
    }
    for (int mode = 0; mode < 6; ++mode) {
      Eigen::VectorXd u(3 * N);
      for (int i = 0; i < N; ++i) {
        const Eigen::Vector3d e = Eigen::Vector3d::Unit(mode % 3);
        u.segment<3>(3 * i) = mode < 3 ? e : Eigen::Vector3d(e.cross(X[i]));
      }
      const double r = (K * u).norm() / (K.norm() * u.norm());
      EXPECT_LT(r, kTol) << "P=" << P << " mode " << mode;
    }
    // A non-rigid (stretching) mode is not in the null space.
    Eigen::VectorXd s(3 * N);
    for (int i = 0; i < N; ++i) s.segment<3>(3 * i) = Eigen::Vector3d(X[i].x(), 0, 0);
    EXPECT_GT(s.dot(K * s), 1e-6 * emax * s.squaredNorm());
  }
}

TEST(Element, StiffnessStructureP1) { check_stiffness_structure<1>(31); }
TEST(Element, StiffnessStructureP2) { check_stiffness_structure<2>(32); }
TEST(Element, StiffnessStructureP3) { check_stiffness_structure<3>(33); }

// 10. Mass and body force.
template <int P>
void check_mass_and_body_force(std::uint32_t seed) {
  constexpr int N = bbfem::kNodes<P>;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> dens(0.5, 3000.0), acc(-10, 10);
  const auto idx = local_order(P);
  for (int t = 0; t < kRandomTets; ++t) {
    const Corners x = bbfem_test::random_tet(rng);
    const double rho = dens(rng);
    const Eigen::Vector3d g(acc(rng), acc(rng), acc(rng));
    const bbfem::ElementGeometry geo = bbfem::element_geometry(x);
    const double V = bbfem_test::tet_volume(x);
    const Eigen::MatrixXd M = bbfem::mass_matrix<P>(geo, rho);
    ASSERT_EQ(M.rows(), N);
    const double mmax = max_abs(M);
    EXPECT_LE(max_abs(M - M.transpose()), kTol * mmax);
    Eigen::LLT<Eigen::MatrixXd> llt(M);
    EXPECT_EQ(llt.info(), Eigen::Success) << "mass not positive definite, P=" << P;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(M);
    EXPECT_GT(es.eigenvalues()[0], 1e-6 * es.eigenvalues()[N - 1]);
    EXPECT_NEAR(M.sum(), rho * V, kTol * rho * V);

    // Against quadrature of rho B_I B_J and rho g B_I.
    Eigen::MatrixXd MQ = Eigen::MatrixXd::Zero(N, N);
    Eigen::VectorXd fq = Eigen::VectorXd::Zero(N);
    for (const auto& q : bbfem_test::physical_rule(x)) {
      const Eigen::Vector4d l = bbfem_test::barycentric(x, q.x);
      Eigen::VectorXd b(N);
      for (int i = 0; i < N; ++i) b[i] = bernstein_direct(idx[i], l);
      MQ += q.weight * rho * b * b.transpose();
      fq += q.weight * rho * b;
    }
    EXPECT_LE(rel_diff(M, MQ), kTol) << "P=" << P;

    const Eigen::VectorXd f = bbfem::body_force<P>(geo, rho, g);
    ASSERT_EQ(f.size(), 3 * N);
    const double fscale = rho * V * g.norm();
    for (int a = 0; a < 3; ++a) {
      double s = 0;
      for (int i = 0; i < N; ++i) s += f[3 * i + a];
      EXPECT_NEAR(s, rho * V * g[a], kTol * fscale) << "P=" << P;
    }
    for (int i = 0; i < N; ++i)
      EXPECT_LE((f.segment<3>(3 * i) - fq[i] * g).norm(), kTol * fscale) << "P=" << P;
    if (P == 2) {
      for (int i = 0; i < N; ++i)
        EXPECT_LE((f.segment<3>(3 * i) - rho * g * V / 10).norm(), kTol * fscale);
    }
    // Consistency: f = (M (x) I_3) applied to the constant field g.
    for (int i = 0; i < N; ++i)
      EXPECT_LE((f.segment<3>(3 * i) - M.row(i).sum() * g).norm(), kTol * fscale);
  }
}

TEST(Element, MassAndBodyForceP1) { check_mass_and_body_force<1>(41); }
TEST(Element, MassAndBodyForceP2) { check_mass_and_body_force<2>(42); }
TEST(Element, MassAndBodyForceP3) { check_mass_and_body_force<3>(43); }

// 11. Rigid motions and scaling of the tet.
template <int P>
void check_invariance(std::uint32_t seed) {
  constexpr int N = bbfem::kNodes<P>;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> shift(-10, 10), sc(0.2, 5.0);
  for (int t = 0; t < kRandomTets; ++t) {
    const Corners x = bbfem_test::random_tet(rng);
    const bbfem::Lame m = random_lame(rng);
    const double rho = 2.5;
    const Eigen::MatrixXd K = bbfem::stiffness_matrix<P>(bbfem::element_geometry(x), m);
    const Eigen::MatrixXd M = bbfem::mass_matrix<P>(bbfem::element_geometry(x), rho);

    const Eigen::Matrix3d Q = random_rotation(rng);
    ASSERT_NEAR(Q.determinant(), 1.0, 1e-14);
    const Eigen::Vector3d d(shift(rng), shift(rng), shift(rng));
    const Corners xr = (Q * x).colwise() + d;
    const bbfem::ElementGeometry gr = bbfem::element_geometry(xr);
    const Eigen::MatrixXd Kr = bbfem::stiffness_matrix<P>(gr, m);
    const Eigen::MatrixXd R = block_diag(N, Q);
    EXPECT_LE(rel_diff(Kr, R * K * R.transpose()), kTol) << "P=" << P << " rotation";
    EXPECT_LE(rel_diff(bbfem::mass_matrix<P>(gr, rho), M), kTol) << "P=" << P;

    const Corners xt = x.colwise() + d;
    EXPECT_LE(rel_diff(bbfem::stiffness_matrix<P>(bbfem::element_geometry(xt), m), K), kTol)
        << "P=" << P << " translation";
    EXPECT_LE(rel_diff(bbfem::mass_matrix<P>(bbfem::element_geometry(xt), rho), M), kTol);

    // Uniform scaling by s: K scales as s (V / L^2), M as s^3.
    const double s = sc(rng);
    const Corners xs = s * x;
    EXPECT_LE(rel_diff(bbfem::stiffness_matrix<P>(bbfem::element_geometry(xs), m), s * K), kTol);
    EXPECT_LE(rel_diff(bbfem::mass_matrix<P>(bbfem::element_geometry(xs), rho), s * s * s * M),
              kTol);
  }
}

TEST(Element, InvarianceP1) { check_invariance<1>(51); }
TEST(Element, InvarianceP2) { check_invariance<2>(52); }
TEST(Element, InvarianceP3) { check_invariance<3>(53); }

// Relabelling the corners by an even permutation (orientation kept) permutes
// the control points: node I of the relabelled tet is node J of the original
// with J[sigma(c)] = I[c].
template <int P>
void check_relabelling(std::uint32_t seed) {
  constexpr int N = bbfem::kNodes<P>;
  std::mt19937 rng(seed);
  const auto idx = local_order(P);
  const int perms[][4] = {{1, 2, 0, 3}, {1, 0, 3, 2}, {3, 0, 2, 1}, {2, 3, 0, 1}};
  for (int t = 0; t < 3; ++t) {
    const Corners x = bbfem_test::random_tet(rng);
    const bbfem::Lame m = random_lame(rng);
    const Eigen::MatrixXd K = bbfem::stiffness_matrix<P>(bbfem::element_geometry(x), m);
    const Eigen::MatrixXd M = bbfem::mass_matrix<P>(bbfem::element_geometry(x), 1.0);
    for (const auto& sigma : perms) {
      Corners y;
      for (int c = 0; c < 4; ++c) y.col(c) = x.col(sigma[c]);
      ASSERT_GT(bbfem_test::tet_volume(y), 0);
      std::vector<int> map(N);
      for (int i = 0; i < N; ++i) {
        MultiIndex J{};
        for (int c = 0; c < 4; ++c) J[sigma[c]] = idx[i][c];
        map[i] = static_cast<int>(std::find(idx.begin(), idx.end(), J) - idx.begin());
        ASSERT_LT(map[i], N);
      }
      const Eigen::MatrixXd Ky = bbfem::stiffness_matrix<P>(bbfem::element_geometry(y), m);
      const Eigen::MatrixXd My = bbfem::mass_matrix<P>(bbfem::element_geometry(y), 1.0);
      Eigen::MatrixXd Kp(3 * N, 3 * N), Mp(N, N);
      for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j) {
          Kp.block<3, 3>(3 * i, 3 * j) = K.block<3, 3>(3 * map[i], 3 * map[j]);
          Mp(i, j) = M(map[i], map[j]);
        }
      EXPECT_LE(rel_diff(Ky, Kp), kTol) << "P=" << P;
      EXPECT_LE(rel_diff(My, Mp), kTol) << "P=" << P;
    }
  }
}

TEST(Element, CornerRelabellingP2) { check_relabelling<2>(61); }
TEST(Element, CornerRelabellingP3) { check_relabelling<3>(62); }

// The local order used by these tests is the library's.
TEST(Element, LocalOrderMatchesLibrary) {
  for (int p = 1; p <= 3; ++p) {
    const auto idx = local_order(p);
    ASSERT_EQ(static_cast<int>(idx.size()), (p + 1) * (p + 2) * (p + 3) / 6);
    const auto& lib = bbfem::multi_indices(p);
    ASSERT_EQ(lib.size(), idx.size());
    for (std::size_t i = 0; i < idx.size(); ++i) EXPECT_EQ(lib[i], idx[i]);
  }
}

}  // namespace
