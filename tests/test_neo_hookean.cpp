// The neo-Hookean material (materials/neo_hookean.hpp) and its quadrature
// (materials/element_quadrature.hpp): the rules against exact integrals,
// every derivative against central differences, the small-strain limit
// against the linear element, objectivity, the patch test, a uniaxial
// stretch against its closed form through the static solve, and energy
// conservation of a free vibration through the integrators.
#include "mesh_fixtures.hpp"
#include "test_support.hpp"
#include <bbfem/bb/bb_space.hpp>
#include <bbfem/bb/bernstein.hpp>
#include <bbfem/fem/boundary.hpp>
#include <bbfem/fem/element.hpp>
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/fem/static_solver.hpp>
#include <bbfem/integrators/make_integrator.hpp>
#include <bbfem/materials/element_quadrature.hpp>
#include <bbfem/materials/neo_hookean.hpp>
#include <bbfem/util/error.hpp>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

namespace bbfem {
namespace {

using bbfem_test::random_rotation;
using bbfem_test::random_vector;

constexpr double kYoung = 1e6, kPoisson = 0.3;

/// An irregular tet (no right angles, no symmetry).
Eigen::Matrix<double, 3, 4> test_corners() {
  Eigen::Matrix<double, 3, 4> c;
  c << 0.0, 1.0, 0.2, 0.1,  //
      0.0, 0.1, 0.9, 0.2,   //
      0.0, 0.05, 0.1, 1.1;
  return 0.1 * c;
}

/// The rest data of one element as the mechanical system builds it.
template <int P>
ElementRest<kNodes<P>> element_rest(const Eigen::Matrix<double, 3, 4>& corners, int rule = -1) {
  constexpr int N = kNodes<P>;
  const ElementGeometry g = element_geometry(corners);
  const Lame l = lame_from_young_poisson(kYoung, kPoisson);
  ElementRest<N> r;
  r.K0 = stiffness_matrix<P>(g, l);
  for (int c = 0; c < 4; ++c) r.X.template segment<3>(3 * c) = corners.col(c);
  if constexpr (P == 2)
    for (int k = 0; k < 6; ++k)
      r.X.template segment<3>(12 + 3 * k) = 0.5 * (corners.col(kTetEdges[k][0]) + corners.col(kTetEdges[k][1]));
  r.grad_lambda = g.grad_lambda;
  r.lambda = l.lambda;
  r.mu = l.mu;
  r.quadrature = element_quadrature<N>(tet_rule(rule >= 0 ? rule : default_quadrature_degree(P)), g.grad_lambda, g.volume);
  return r;
}

/// x = A X + a quadratic bend + a seeded perturbation of the given size
/// (relative to the element size 0.1).
template <int N>
NodeVector<N> deformed(const NodeVector<N>& X, const Eigen::Matrix3d& A, double noise, std::uint32_t seed) {
  NodeVector<N> x;
  for (int i = 0; i < N; ++i) {
    const Eigen::Vector3d Xi = X.template segment<3>(3 * i);
    x.template segment<3>(3 * i) = A * Xi + Eigen::Vector3d(0, 0, 2.0 * Xi.x() * Xi.x());
  }
  x += 0.1 * noise * random_vector(3 * N, seed);
  return x;
}

/// Deformations of every kind: stretch, shear, compression, and a rotated stretch.
std::vector<Eigen::Matrix3d> deformation_gradients() {
  Eigen::Matrix3d stretch = Eigen::Vector3d(1.6, 0.85, 0.9).asDiagonal();
  Eigen::Matrix3d shear = Eigen::Matrix3d::Identity();
  shear(0, 1) = 0.7;
  shear(2, 0) = -0.3;
  Eigen::Matrix3d compress = Eigen::Vector3d(0.55, 1.1, 1.05).asDiagonal();
  return {stretch, shear, compress, random_rotation(7) * stretch};
}

template <typename D>
double max_abs(const Eigen::MatrixBase<D>& m) {
  return m.cwiseAbs().maxCoeff();
}

// ---------------------------------------------------------------------------
// Quadrature and basis

TEST(NeoHookeanQuadrature, RulesIntegrateEveryMonomialOfTheirDegreeExactly) {
  // int_T lambda^alpha dV / V = 3! alpha! / (|alpha| + 3)!  (Lai & Schumaker).
  for (int degree : {1, 2, 5}) {
    const TetRule& rule = tet_rule(degree);
    double weights = 0;
    for (double w : rule.weights) {
      EXPECT_GT(w, 0);
      weights += w;
    }
    EXPECT_NEAR(weights, 1.0, 1e-15);
    double worst = 0, next = 0;
    for (int d = 0; d <= degree + 1; ++d)
      for (const MultiIndex& I : multi_indices(d)) {
        double q = 0;
        for (std::size_t k = 0; k < rule.points.size(); ++k) {
          double m = 1;
          for (int c = 0; c < 4; ++c) m *= std::pow(rule.points[k][c], I[c]);
          q += rule.weights[k] * m;
        }
        double exact = 6.0 / factorial(d + 3);
        for (int c = 0; c < 4; ++c) exact *= factorial(I[c]);
        (d <= degree ? worst : next) = std::max(d <= degree ? worst : next, std::abs(q - exact) / exact);
      }
    EXPECT_LT(worst, 1e-14) << "rule of degree " << degree;
    EXPECT_GT(next, 1e-6) << "rule of degree " << degree << " is exact beyond its degree: a wrong table?";
  }
  EXPECT_EQ(tet_rule(2).points.size(), 4u);
  EXPECT_EQ(tet_rule(5).points.size(), 14u);
  EXPECT_THROW(tet_rule(6), std::invalid_argument);
}

TEST(NeoHookeanQuadrature, BernsteinGradientsMatchDifferencesOfTheBasis) {
  const Eigen::Matrix<double, 3, 4> corners = test_corners();
  const ElementGeometry g = element_geometry(corners);
  const auto barycentric = [&](const Eigen::Vector3d& x) {
    Eigen::Vector4d b;
    b.tail<3>() = g.grad_lambda.bottomRows<3>() * (x - corners.col(0));
    b[0] = 1 - b.tail<3>().sum();
    return b;
  };
  const Eigen::Vector3d x0 = corners * Eigen::Vector4d(0.1, 0.2, 0.3, 0.4);
  const Eigen::Vector4d b0 = barycentric(x0);
  EXPECT_NEAR((corners * b0 - x0).norm(), 0, 1e-15);
  const Eigen::Matrix<double, 10, 3> G = bernstein_gradients<10>(g.grad_lambda, b0);
  const double h = 1e-6;
  double worst = 0;
  for (int I = 0; I < 10; ++I)
    for (int a = 0; a < 3; ++a) {
      const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(a);
      const double fd =
          (evaluate(multi_indices(2)[I], barycentric(x0 + e)) - evaluate(multi_indices(2)[I], barycentric(x0 - e))) /
          (2 * h);
      worst = std::max(worst, std::abs(fd - G(I, a)));
    }
  EXPECT_LT(worst, 1e-7 * max_abs(G));
  // The basis sums to 1: its gradients sum to 0.
  EXPECT_LT(G.colwise().sum().norm(), 1e-12 * max_abs(G));
  EXPECT_LT(bernstein_gradients<4>(g.grad_lambda, b0).colwise().sum().norm(), 1e-12 * max_abs(G));
}

// ---------------------------------------------------------------------------
// The element

template <int P>
void check_derivatives(int rule) {
  constexpr int N = kNodes<P>;
  const ElementRest<N> rest = element_rest<P>(test_corners(), rule);
  for (bool projected : {false, true}) {
    NeoHookeanOptions o;
    o.projected_tangent = projected;
    const NeoHookeanMaterial<N> material(o);
    int k = 0;
    for (const Eigen::Matrix3d& A : deformation_gradients()) {
      SCOPED_TRACE("P" + std::to_string(P) + " rule " + std::to_string(rule) + " deformation " + std::to_string(k));
      const NodeVector<N> x = deformed<N>(rest.X, A, 0.03, 11 + k++);
      NodeVector<N> f;
      NodeMatrix<N> K;
      const MaterialEvaluation ev = material.force(rest, x, f, &K);
      ASSERT_FALSE(ev.undefined);
      ASSERT_GT(ev.det_F, 0);
      const double h = 1e-7;
      NodeVector<N> f_fd, fp, fm;
      NodeMatrix<N> K_fd;
      for (int i = 0; i < 3 * N; ++i) {
        NodeVector<N> xp = x, xm = x;
        xp[i] += h;
        xm[i] -= h;
        f_fd[i] = (material.energy(rest, xp) - material.energy(rest, xm)) / (2 * h);
        material.force(rest, xp, fp, nullptr);
        material.force(rest, xm, fm, nullptr);
        K_fd.col(i) = (fp - fm) / (2 * h);
      }
      EXPECT_LT(max_abs(f - f_fd), 1e-6 * max_abs(f)) << "force against differences of the energy";
      if (!projected) {
        EXPECT_LT(max_abs(K - K_fd), 1e-6 * max_abs(K)) << "tangent against differences of the force";
        EXPECT_LT(max_abs(K - K.transpose()), 1e-12 * max_abs(K));
      } else {
        // Positive semidefinite; where the exact tangent already is (no
        // negative eigenvalue at any point), it is the exact one.
        const Eigen::SelfAdjointEigenSolver<NodeMatrix<N>> eig(K);
        EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-10 * max_abs(K));
      }
    }
  }
}

TEST(NeoHookeanElement, ForceIsTheEnergyGradientAndTangentTheForceJacobianP1) { check_derivatives<1>(-1); }
TEST(NeoHookeanElement, ForceIsTheEnergyGradientAndTangentTheForceJacobianP2) { check_derivatives<2>(-1); }
TEST(NeoHookeanElement, ForceIsTheEnergyGradientAndTangentTheForceJacobianP2Degree5Rule) { check_derivatives<2>(5); }

TEST(NeoHookeanElement, ProjectedTangentIsTheExactOneWhereThatIsDefinite) {
  const ElementRest<10> rest = element_rest<2>(test_corners());
  NeoHookeanOptions o;
  o.projected_tangent = true;
  const NeoHookeanMaterial<10> exact, projected(o);
  // A uniform dilation by 5 %: dP/dF is positive definite (on the
  // rotations too, where it is mu (1 - 1/s^2) + lambda ln J / s^2 > 0).
  const NodeVector<10> x = 1.05 * rest.X;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> A(
      neo_hookean_elasticity(1.05 * Eigen::Matrix3d::Identity(), rest.lambda, rest.mu));
  ASSERT_GT(A.eigenvalues().minCoeff(), 0);
  NodeVector<10> f1, f2;
  NodeMatrix<10> K1, K2;
  exact.force(rest, x, f1, &K1);
  projected.force(rest, x, f2, &K2);
  EXPECT_EQ(f1, f2);
  EXPECT_LT(max_abs(K1 - K2), 1e-10 * max_abs(K1));
  // Strong compression: the exact tangent is indefinite, the projection is not.
  const NodeVector<10> y = deformed<10>(rest.X, Eigen::Vector3d(0.3, 1.0, 1.0).asDiagonal(), 0.0, 1);
  exact.force(rest, y, f1, &K1);
  projected.force(rest, y, f2, &K2);
  EXPECT_LT(Eigen::SelfAdjointEigenSolver<NodeMatrix<10>>(K1).eigenvalues().minCoeff(), -1e-3 * max_abs(K1));
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<NodeMatrix<10>>(K2).eigenvalues().minCoeff(), -1e-10 * max_abs(K2));
}

template <int P>
void check_small_strain() {
  constexpr int N = kNodes<P>;
  const ElementRest<N> rest = element_rest<P>(test_corners());
  const NeoHookeanMaterial<N> material;
  NodeVector<N> f;
  NodeMatrix<N> K;
  // At rest: no force, and the tangent is K0 (the rule is exact for it).
  material.force(rest, rest.X, f, &K);
  EXPECT_LT(max_abs(f), 1e-9 * max_abs(rest.K0) * 0.1);
  EXPECT_LT(max_abs(K - rest.K0), 1e-12 * max_abs(rest.K0));
  EXPECT_NEAR(material.energy(rest, rest.X), 0.0, 1e-12 * max_abs(rest.K0) * 0.01);
  // At x = X + eps d: f - K0 eps d = O(eps^2), K - K0 = O(eps): tenfold
  // smaller eps, a hundred- and tenfold smaller differences.
  const NodeVector<N> d = 0.1 * random_vector(3 * N, 5);
  double force_gap[2], tangent_gap[2], energy_gap[2];
  const double eps[2] = {1e-3, 1e-4};
  for (int k = 0; k < 2; ++k) {
    const NodeVector<N> u = eps[k] * d;
    material.force(rest, rest.X + u, f, &K);
    force_gap[k] = (f - rest.K0 * u).norm() / (rest.K0 * u).norm();
    tangent_gap[k] = (K - rest.K0).norm() / rest.K0.norm();
    energy_gap[k] = std::abs(material.energy(rest, rest.X + u) - 0.5 * u.dot(rest.K0 * u)) / (0.5 * u.dot(rest.K0 * u));
  }
  std::printf("P%d small strain: relative |f - K0 u| %.2e -> %.2e, |K - K0| %.2e -> %.2e, energy %.2e -> %.2e\n", P,
              force_gap[0], force_gap[1], tangent_gap[0], tangent_gap[1], energy_gap[0], energy_gap[1]);
  // Relative gaps are O(eps) for all three (absolute O(eps^2) for the force).
  EXPECT_NEAR(force_gap[0] / force_gap[1], 10.0, 0.5);
  EXPECT_NEAR(tangent_gap[0] / tangent_gap[1], 10.0, 0.5);
  EXPECT_NEAR(energy_gap[0] / energy_gap[1], 10.0, 0.5);
  EXPECT_LT(force_gap[1], 1e-2);
}

TEST(NeoHookeanElement, SmallStrainLimitIsTheLinearElementP1) { check_small_strain<1>(); }
TEST(NeoHookeanElement, SmallStrainLimitIsTheLinearElementP2) { check_small_strain<2>(); }

TEST(NeoHookeanElement, RigidMotionOfADeformedStateRotatesForceAndTangent) {
  const ElementRest<10> rest = element_rest<2>(test_corners());
  const NeoHookeanMaterial<10> material;
  const NodeVector<10> x = deformed<10>(rest.X, deformation_gradients()[1], 0.03, 3);
  const Eigen::Matrix3d Q = random_rotation(21);
  const Eigen::Vector3d t(0.3, -1.0, 2.0);
  NodeVector<10> y, f, g;
  NodeMatrix<10> K, L, Qb = NodeMatrix<10>::Zero();
  for (int i = 0; i < 10; ++i) {
    y.segment<3>(3 * i) = Q * x.segment<3>(3 * i) + t;
    Qb.block<3, 3>(3 * i, 3 * i) = Q;
  }
  material.force(rest, x, f, &K);
  material.force(rest, y, g, &L);
  EXPECT_LT(max_abs(g - Qb * f), 1e-10 * max_abs(f));
  EXPECT_LT(max_abs(L - Qb * K * Qb.transpose()), 1e-10 * max_abs(K));
  EXPECT_NEAR(material.energy(rest, y), material.energy(rest, x), 1e-12 * material.energy(rest, x));
  // Internal forces carry no net force or torque.
  Eigen::Vector3d net = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
  for (int i = 0; i < 10; ++i) {
    net += f.segment<3>(3 * i);
    torque += x.segment<3>(3 * i).cross(f.segment<3>(3 * i));
  }
  EXPECT_LT(net.norm(), 1e-10 * max_abs(f));
  EXPECT_LT(torque.norm(), 1e-10 * max_abs(f) * 0.1);
  // The damping stiffness is blind to rigid velocities of the moved state.
  NodeMatrix<10> Kd;
  material.damping_stiffness(rest, y, Kd);
  NodeVector<10> spin;
  for (int i = 0; i < 10; ++i) spin.segment<3>(3 * i) = Eigen::Vector3d(0.2, 1.0, -0.5).cross(y.segment<3>(3 * i));
  EXPECT_LT((Kd * spin).norm(), 1e-10 * Kd.norm() * spin.norm());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<NodeMatrix<10>>(Kd).eigenvalues().minCoeff(), -1e-10 * Kd.norm());
}

TEST(NeoHookeanElement, StressIsBonetWoodsCauchyStress) {
  // sigma = mu/J (b - I) + lambda/J ln J I (Bonet & Wood, the Cauchy form),
  // and the Euler-Almansi strain (I - b^-1) / 2, at every point of a
  // homogeneous deformation.
  const ElementRest<10> rest = element_rest<2>(test_corners());
  const NeoHookeanMaterial<10> material;
  const Eigen::Matrix3d F = random_rotation(4) * deformation_gradients()[1];
  NodeVector<10> x;
  for (int i = 0; i < 10; ++i) x.segment<3>(3 * i) = F * rest.X.segment<3>(3 * i);
  const Eigen::Matrix3d b = F * F.transpose();
  const double J = F.determinant();
  const Eigen::Matrix3d sigma =
      rest.mu / J * (b - Eigen::Matrix3d::Identity()) + rest.lambda / J * std::log(J) * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d e = 0.5 * (Eigen::Matrix3d::Identity() - b.inverse());
  for (const Eigen::Vector4d& p : {Eigen::Vector4d(0.25, 0.25, 0.25, 0.25), Eigen::Vector4d(1, 0, 0, 0),
                                   Eigen::Vector4d(0.1, 0.5, 0.0, 0.4)}) {
    const StressStrain s = material.stress_strain(rest, x, p);
    EXPECT_LT(max_abs(s.cauchy - sigma), 1e-10 * max_abs(sigma));
    EXPECT_LT(max_abs(s.strain - e), 1e-12);
  }
}

TEST(NeoHookeanElement, NoForceAtNonPositiveJ) {
  const ElementRest<10> rest = element_rest<2>(test_corners());
  const NeoHookeanMaterial<10> material;
  const NodeVector<10> x = deformed<10>(rest.X, Eigen::Vector3d(1, 1, -0.5).asDiagonal(), 0.0, 1);
  NodeVector<10> f;
  NodeMatrix<10> K;
  const MaterialEvaluation ev = material.force(rest, x, f, &K);
  EXPECT_TRUE(ev.undefined);
  EXPECT_LE(ev.det_F, 0);
  EXPECT_FALSE(f.allFinite());
  EXPECT_TRUE(std::isinf(material.energy(rest, x)));
}

// ---------------------------------------------------------------------------
// Through the mechanical system

MaterialSpec neo_hookean(double young = kYoung) {
  MaterialSpec m;
  m.model = MaterialSpec::Model::neo_hookean;
  m.young = young;
  m.poisson = kPoisson;
  m.density = 1000;
  return m;
}

/// The free-DOF part of the control values of x = F X (exact: a linear
/// field's BB coefficients are its values at the domain points).
Eigen::VectorXd homogeneous(const Model& m, const Eigen::Matrix3d& F) {
  Eigen::VectorXd u(3 * m.space.num_control_points());
  for (int k = 0; k < m.space.num_control_points(); ++k)
    u.segment<3>(3 * k) = (F - Eigen::Matrix3d::Identity()) * m.space.rest_positions[k];
  return u;
}

/// Patch test on the MacNeal-Harder cube: (1) the homogeneous finite
/// deformation x = F X balances, at every control point, exactly the
/// consistent nominal traction P(F) N of the boundary faces (zero at the
/// interior ones); (2) with the boundary control points prescribed to F X,
/// Newton from a disturbed start finds F X inside to round-off.
void patch_test(int degree) {
  const Model m = make_model(testing::macneal_harder_cube(), degree, neo_hookean(), {});
  MechanicalSystem system(m, MechanicalOptions{}, Eigen::VectorXd::Zero(m.num_free()));
  Eigen::Matrix3d F;
  F << 1.3, 0.2, -0.1, 0.05, 0.8, 0.15, 0.1, -0.2, 1.1;
  const Lame l = lame_from_young_poisson(kYoung, kPoisson);
  const Eigen::Matrix3d P = neo_hookean_stress(F, l.lambda, l.mu);
  const Eigen::VectorXd exact = homogeneous(m, F);
  // (1) The traction load: a face of rest area A and outward normal N
  // gives each of its control points A * p! 2! / (p+2)! times P N.
  Eigen::VectorXd load = Eigen::VectorXd::Zero(exact.size());
  const double share = degree == 1 ? 1.0 / 3 : 1.0 / 6;
  for (const BoundaryFace& bf : boundary_faces(m.mesh)) {
    const std::vector<int> local = face_local_nodes(degree, bf.opposite);
    const Eigen::Vector3d a = m.mesh.vertices[m.mesh.tets[bf.tet][local[0]]],
                          b = m.mesh.vertices[m.mesh.tets[bf.tet][local[1]]],
                          c = m.mesh.vertices[m.mesh.tets[bf.tet][local[2]]],
                          o = m.mesh.vertices[m.mesh.tets[bf.tet][bf.opposite]];
    Eigen::Vector3d n = 0.5 * (b - a).cross(c - a);  // area times unit normal
    if (n.dot(a - o) < 0) n = -n;
    for (int i : local) load.segment<3>(3 * m.space.nodes(bf.tet)[i]) += share * P * n;
  }
  Eigen::VectorXd f;
  system.internal_force(exact, f);
  EXPECT_LT(max_abs(f - load), 1e-10 * max_abs(load)) << "P" << degree;
  // (2) Dirichlet patch: Newton on the interior control points.
  const int nn = m.space.num_control_points();
  std::vector<int> inner;
  for (int k = 0; k < nn; ++k) {
    const Vec3& X = m.space.rest_positions[k];
    if (!((X.array().abs() < 1e-12).any() || ((X.array() - 1).abs() < 1e-12).any()))
      for (int c = 0; c < 3; ++c) inner.push_back(3 * k + c);
  }
  ASSERT_FALSE(inner.empty());
  // From F X disturbed inside by 5 % of the displacement (Newton has no
  // line search here: a start at rest could invert an element).
  Eigen::VectorXd u = exact;
  const Eigen::VectorXd noise = random_vector(u.size(), 9);
  for (int i : inner) u[i] += 0.05 * max_abs(exact) * noise[i];
  CscMatrix K;
  double residual = 0;
  int iterations = 0;
  for (; iterations < 30; ++iterations) {
    system.internal_force_and_tangent(u, f, K);
    const Eigen::MatrixXd Kd = K.to_dense();
    Eigen::MatrixXd Kii(inner.size(), inner.size());
    Eigen::VectorXd r(inner.size());
    for (std::size_t a = 0; a < inner.size(); ++a) {
      r[a] = f[inner[a]];
      for (std::size_t b = 0; b < inner.size(); ++b) Kii(a, b) = Kd(inner[a], inner[b]);
    }
    residual = r.norm();
    if (residual < 1e-10 * max_abs(load)) break;
    const Eigen::VectorXd du = Kii.lu().solve(-r);
    for (std::size_t a = 0; a < inner.size(); ++a) u[inner[a]] += du[a];
  }
  EXPECT_LT(residual, 1e-10 * max_abs(load)) << "P" << degree << " after " << iterations << " iterations";
  double err = 0;
  for (int i : inner) err = std::max(err, std::abs(u[i] - exact[i]));
  EXPECT_LT(err, 1e-11 * max_abs(exact)) << "P" << degree;
}

TEST(NeoHookeanSystem, PatchTestP1) { patch_test(1); }
TEST(NeoHookeanSystem, PatchTestP2) { patch_test(2); }

/// The uniaxial state F = diag(l1, l2, l2) with free lateral faces: P22 = 0,
///   mu (l2^2 - 1) + lambda ln(l1 l2^2) = 0   (times l2, from P = mu (F - F^-T) + lambda ln J F^-T),
/// solved by bisection (the left side increases with l2), and
///   P11 = mu (l1 - 1/l1) + lambda ln J / l1.
struct Uniaxial {
  double l1 = 1, l2 = 1, P11 = 0;
  explicit Uniaxial(double stretch) : l1(stretch) {
    const Lame l = lame_from_young_poisson(kYoung, kPoisson);
    double lo = 1e-3, hi = 10;
    for (int k = 0; k < 200; ++k) {
      const double mid = 0.5 * (lo + hi);
      (l.mu * (mid * mid - 1) + l.lambda * std::log(l1 * mid * mid) > 0 ? hi : lo) = mid;
    }
    l2 = 0.5 * (lo + hi);
    P11 = l.mu * (l1 - 1 / l1) + l.lambda * std::log(l1 * l2 * l2) / l1;
  }
};

/// A 1 x 0.2 x 0.2 bar on rollers (x = 0: ux, y = 0: uy, z = 0: uz), the
/// face x = 1 pulled by the dead load P11 * 0.04.
struct RollerBar {
  Model model;
  Eigen::VectorXd load;
  RollerBar(int degree, double total_force) {
    std::vector<FixedSpec> fixed(3);
    for (int a = 0; a < 3; ++a) {
      fixed[a].box = {Vec3::Constant(-1), Vec3::Constant(2)};
      fixed[a].box.min[a] = -1e-9;
      fixed[a].box.max[a] = 1e-9;
      fixed[a].components = {a == 0, a == 1, a == 2};
    }
    model = make_model(box_mesh(Vec3(1, 0.2, 0.2), {3, 1, 1}), degree, neo_hookean(), fixed);
    LoadSpec l;
    l.box = {Vec3(1 - 1e-9, -1, -1), Vec3(1 + 1e-9, 1, 1)};
    l.total_force = Vec3(total_force, 0, 0);
    load = restrict_to_free(model, traction_load(model, boundary_faces(model.mesh), l, 0));
  }
};

TEST(NeoHookeanSystem, UniaxialStretchAndCompressionMatchTheClosedForm) {
  for (int degree : {1, 2})
    for (double stretch : {2.0, 1.5, 0.7, 0.5}) {
      const Uniaxial closed(stretch);
      RollerBar bar(degree, closed.P11 * 0.04);
      MechanicalSystem system(bar.model, MechanicalOptions{}, bar.load);
      auto solver = make_klu_solver();
      StaticOptions options;
      options.newton.tol = 1e-12;
      const StaticResult r = solve_static(system, *solver, options);
      const Eigen::VectorXd u = expand_from_free(bar.model, r.u);
      const Eigen::VectorXd expected = homogeneous(bar.model, Eigen::Vector3d(closed.l1, closed.l2, closed.l2).asDiagonal());
      const double err = max_abs(u - expected) / max_abs(expected);
      std::printf("P%d stretch %.2f: lateral stretch %.6f, P11 %.6g Pa; %d load steps, %d cuts, %d Newton iterations; "
                  "error %.1e\n",
                  degree, stretch, closed.l2, closed.P11, r.load_steps, r.load_step_cuts, r.newton_iterations, err);
      EXPECT_LT(err, 1e-9) << "P" << degree << " stretch " << stretch;
    }
}

TEST(NeoHookeanSystem, AnInvertingNewtonUpdateIsShortenedNotFatal) {
  // Compression to l1 = 0.3 in one increment: the first Newton update from
  // rest is the linear answer u = K0^-1 f (a strain of about -2), which
  // inverts the elements; the line search sees StateError there and
  // shortens the update.
  const Uniaxial closed(0.3);
  RollerBar bar(2, closed.P11 * 0.04);
  MechanicalSystem system(bar.model, MechanicalOptions{}, bar.load);
  CscMatrix K;
  Eigen::VectorXd f;
  system.internal_force_and_tangent(Eigen::VectorXd::Zero(system.size()), f, K);
  const Eigen::VectorXd linear = K.to_dense().ldlt().solve(bar.load);
  EXPECT_THROW(system.internal_force(linear, f), StateError);
  try {
    system.internal_force(linear, f);
  } catch (const StateError& e) {
    EXPECT_NE(std::string(e.what()).find("J = det F <= 0"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(std::isinf(system.elastic_energy(linear)));
  auto solver = make_klu_solver();
  StaticOptions options;
  options.newton.tol = 1e-12;
  const StaticResult r = solve_static(system, *solver, options);
  EXPECT_EQ(r.load_factor, 1.0);
  const Eigen::VectorXd expected = homogeneous(bar.model, Eigen::Vector3d(closed.l1, closed.l2, closed.l2).asDiagonal());
  EXPECT_LT(max_abs(expand_from_free(bar.model, r.u) - expected), 1e-9 * max_abs(expected));
}

TEST(NeoHookeanSystem, TangentChoices) {
  FixedSpec wall;
  wall.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
  const Model m = make_model(box_mesh(Vec3(1, 0.2, 0.2), {2, 1, 1}), 2, neo_hookean(), {wall});
  MechanicalOptions warped;
  warped.tangent = CorotationTangent::warped;
  EXPECT_THROW(MechanicalSystem(m, warped, Eigen::VectorXd::Zero(m.num_free())), InputError);
  MechanicalSystem system(m, MechanicalOptions{}, Eigen::VectorXd::Zero(m.num_free()));
  EXPECT_TRUE(system.symmetric_tangent());
  EXPECT_FALSE(system.is_linear());
  EXPECT_EQ(system.semidefinite_tangent(), CorotationTangent::projected);
  Eigen::VectorXd f;
  CscMatrix K;
  EXPECT_THROW(system.internal_force_and_tangent(Eigen::VectorXd::Zero(m.num_free()), f, K, CorotationTangent::warped),
               InputError);
}

// ---------------------------------------------------------------------------
// Dynamics: a cantilever set swinging with no damping, no load

struct Swing {
  double energy_drift = 0;  // max_t |H(t) - H(0)| / H(0)
  double energy_end = 0;    // (H(T) - H(0)) / H(0)
  double tip = 0;           // largest |u| over the run
  long steps = 0;
};

/// A 0.4 x 0.1 x 0.1 P2 cantilever (E = 1e5, first bending frequency near
/// 6.3 rad/s) clamped at x = 0, started at rest shape with the velocity
/// (0, 0, 2 (x / L)^2) m/s: the tip swings out by about 0.3 L, a large
/// rotation with moderate strain. H = kinetic + elastic is conserved by the
/// equations; the integrators keep it to their accuracy.
Swing swing(const IntegratorOptions& spec, double end) {
  FixedSpec wall;
  wall.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
  const Model m = make_model(box_mesh(Vec3(0.4, 0.1, 0.1), {4, 1, 1}), 2, neo_hookean(1e5), {wall});
  MechanicalSystem system(m, MechanicalOptions{}, Eigen::VectorXd::Zero(m.num_free()));
  Eigen::VectorXd v_full = Eigen::VectorXd::Zero(3 * m.space.num_control_points());
  for (int k = 0; k < m.space.num_control_points(); ++k) {
    const double s = m.space.rest_positions[k].x() / 0.4;
    v_full[3 * k + 2] = 2.0 * s * s;
  }
  State state{0.0, Eigen::VectorXd::Zero(m.num_free()), restrict_to_free(m, v_full)};
  auto stepper = make_integrator(spec, system);
  const double H0 = system.kinetic_energy(state.v);
  Swing s;
  const int samples = 40;
  for (int i = 1; i <= samples; ++i) {
    stepper->step_to(state, end * i / samples);
    const double H = system.kinetic_energy(state.v) + system.elastic_energy(state.u);
    s.energy_drift = std::max(s.energy_drift, std::abs(H - H0) / H0);
    s.energy_end = (H - H0) / H0;
    s.tip = std::max(s.tip, state.u.cwiseAbs().maxCoeff());
  }
  s.steps = stepper->summary().steps;
  return s;
}

TEST(NeoHookeanDynamics, FreeSwingConservesEnergyToTheTolerance) {
  const double end = 0.5;  // past the largest deflection (a quarter period is 0.25 s)
  double drift[2];
  const double rtols[2] = {1e-5, 1e-7};
  for (int k = 0; k < 2; ++k) {
    IdaOptions o;
    o.rtol = rtols[k];
    o.atol = 1e-3 * rtols[k];
    const Swing s = swing(o, end);
    drift[k] = s.energy_drift;
    std::printf("IDA rtol %.0e: energy drift %.2e (end %+.2e), largest |u| %.3f m, %ld steps\n", rtols[k], s.energy_drift,
                s.energy_end, s.tip, s.steps);
    EXPECT_GT(s.tip, 0.08);  // a large swing (L = 0.4)
    EXPECT_LT(s.energy_drift, 100 * rtols[k]);
  }
  EXPECT_LT(drift[1], drift[0]);
}

TEST(NeoHookeanDynamics, EveryIntegratorSwingsTheCantilever) {
  const double end = 0.25;
  ArkodeOptions ark;
  ark.rtol = 1e-6;
  ark.atol = 1e-9;
  const Swing a = swing(ark, end);
  GeneralizedAlphaOptions ga;
  ga.dt = 2.5e-3;
  ga.rho_inf = 1.0;  // no numerical dissipation
  const Swing g = swing(ga, end);
  ImplicitEulerOptions ie;
  ie.dt = 2.5e-3;
  ie.full_newton = true;
  const Swing e = swing(ie, end);
  ImplicitEulerOptions lin = ie;
  lin.full_newton = false;  // the linearized scheme: the projected (positive semidefinite) tangent
  const Swing l = swing(lin, end);
  std::printf("ARKODE rtol 1e-6: drift %.2e, %ld steps; generalized-alpha rho 1: drift %.2e; implicit Euler full: "
              "end %+.2e, linearized: end %+.2e\n",
              a.energy_drift, a.steps, g.energy_drift, e.energy_end, l.energy_end);
  EXPECT_LT(a.energy_drift, 1e-4);
  EXPECT_LT(g.energy_drift, 1e-2);  // second order, 100 steps per quarter period
  // Implicit Euler dissipates: the energy falls, never rises.
  for (const Swing* s : {&e, &l}) {
    EXPECT_LT(s->energy_end, 0);
    EXPECT_GT(s->energy_end, -0.5);
    EXPECT_GT(s->tip, 0.05);
  }
}

/// A free P1 cube (E = 1e5) thrown inward, v = -s (X - c), s = 30 / s
/// (at that rate it would reach a point in 1/30 s): the material stops it
/// before J reaches 0 (W grows without bound there) and rebounds it. IDA
/// follows it to its tolerance; implicit Euler takes steps of 0.05 s,
/// longer than the whole compression, whose Newton iterates may pass
/// through J <= 0 (StateError: a shorter update or a cut step).
struct Crush {
  IntegratorSummary summary;
  double smallest_J = 1, energy_drift = 0;
};

Crush crush(const IntegratorOptions& spec, double end) {
  const Model m = make_model(box_mesh(Vec3(1, 1, 1), {2, 2, 2}), 1, neo_hookean(1e5), {});
  MechanicalSystem system(m, MechanicalOptions{}, Eigen::VectorXd::Zero(m.num_free()));
  Eigen::VectorXd v(m.num_free());
  for (int k = 0; k < m.space.num_control_points(); ++k)
    v.segment<3>(3 * k) = -30.0 * (m.space.rest_positions[k] - Vec3(0.5, 0.5, 0.5));
  State state{0.0, Eigen::VectorXd::Zero(m.num_free()), v};
  auto stepper = make_integrator(spec, system);
  const double H0 = system.kinetic_energy(v);
  Crush c;
  for (int i = 1; i <= 50; ++i) {
    stepper->step_to(state, end * i / 50);
    for (double J : system.det_F(state.u)) c.smallest_J = std::min(c.smallest_J, J);
    const double H = system.kinetic_energy(state.v) + system.elastic_energy(state.u);
    c.energy_drift = std::max(c.energy_drift, std::abs(H - H0) / H0);
  }
  c.summary = stepper->summary();
  return c;
}

TEST(NeoHookeanDynamics, ACrushedCubeReboundsWithoutEverReachingJZero) {
  IdaOptions ida;
  ida.rtol = 1e-4;
  ida.atol = 1e-7;
  const Crush a = crush(ida, 0.2);
  ImplicitEulerOptions ie;
  ie.dt = 0.05;
  ie.full_newton = true;
  const Crush b = crush(ie, 0.2);
  std::printf("crushed cube: IDA smallest J %.3f, energy drift %.1e, %ld steps, %ld recoverable failures; implicit "
              "Euler smallest J %.3f, %ld steps, %ld step cuts\n",
              a.smallest_J, a.energy_drift, a.summary.steps, a.summary.recoverable_failures, b.smallest_J,
              b.summary.steps, b.summary.step_cuts);
  EXPECT_GT(a.smallest_J, 0);
  EXPECT_LT(a.smallest_J, 0.2);  // a violent compression
  EXPECT_LT(a.energy_drift, 1e-2);
  EXPECT_GT(b.smallest_J, 0);
  EXPECT_EQ(b.summary.steps, 4);
}

}  // namespace
}  // namespace bbfem
