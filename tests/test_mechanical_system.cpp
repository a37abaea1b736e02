// The assembled corotational system: no ghost forces under rigid motion,
// tangents against finite differences of the global force, and the
// effective matrix of the integrators.
#include "test_support.hpp"
#include "model_fixtures.hpp"
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/util/error.hpp>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <random>

namespace bbfem {
namespace {

MaterialSpec material(MaterialSpec::Model model) {
  MaterialSpec m;
  m.model = model;
  m.young = 1e5;
  m.poisson = 0.35;
  m.density = 800;
  return m;
}

MechanicalOptions options(bool exact = false) {
  MechanicalOptions o;
  o.tangent = exact ? bbfem::CorotationTangent::exact : bbfem::CorotationTangent::warped;
  return o;
}

using testing::with_material;

/// u over the free DOFs that moves every control point by x -> Q x + t.
Eigen::VectorXd rigid_motion(const Model& m, const Eigen::Matrix3d& Q, const Vec3& t) {
  Eigen::VectorXd u(3 * m.space.num_control_points());
  for (int n = 0; n < m.space.num_control_points(); ++n) {
    const Vec3& X = m.space.rest_positions[n];
    u.segment<3>(3 * n) = Q * X + t - X;
  }
  return restrict_to_free(m, u);
}

class RigidMotion : public ::testing::TestWithParam<int> {};

TEST_P(RigidMotion, CorotationalHasNoGhostForcesLinearDoes) {
  const int degree = GetParam();
  const Model m = make_model(box_mesh(Vec3(1, 0.4, 0.3), {3, 2, 2}), degree, material(MaterialSpec::Model::linear), {});
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(m.num_free());
  MechanicalSystem corot(with_material(m, MaterialSpec::Model::corotational), options(), zero);
  MechanicalSystem linear(m, options(), zero);
  std::vector<Eigen::Matrix3d> rotations = {
      Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()).toRotationMatrix(),
      Eigen::AngleAxisd(M_PI, Vec3::UnitX()).toRotationMatrix(),
      Eigen::AngleAxisd(M_PI, Vec3(1, 1, 0).normalized()).toRotationMatrix(),
      bbfem_test::random_rotation(7)};
  // A force scale: the force of a 1 % stretch.
  Eigen::VectorXd stretch = rigid_motion(m, 1.01 * Eigen::Matrix3d::Identity(), Vec3::Zero()), f;
  corot.internal_force(stretch, f);
  const double scale = f.norm(), energy_scale = corot.elastic_energy(stretch);
  ASSERT_GT(scale, 0);
  for (const Eigen::Matrix3d& Q : rotations) {
    const Eigen::VectorXd u = rigid_motion(m, Q, Vec3(0.3, -2, 5));
    corot.internal_force(u, f);
    EXPECT_LT(f.norm(), 1e-10 * scale);
    EXPECT_LT(std::abs(corot.elastic_energy(u)), 1e-12 * energy_scale);
    linear.internal_force(u, f);
    EXPECT_GT(f.norm(), 10 * scale);  // the ghost forces corotation removes
  }
  EXPECT_EQ(corot.counters().rotation_updates, corot.counters().force_evaluations);
  EXPECT_EQ(linear.counters().rotation_updates, 0);
}

TEST_P(RigidMotion, InternalForceScaleBoundsItsRoundOff) {
  // At a rigid motion the corotational force vanishes analytically, so what
  // is computed is round-off: it stays below 1e-15 of the force scale (the
  // absolute Newton test), and the scale grows with the distance from the
  // origin as the round-off of the positions does. A linear material's scale
  // is || |K| |u| ||, at least ||K u||.
  const int degree = GetParam();
  const Model m = make_model(box_mesh(Vec3(1, 0.4, 0.3), {3, 2, 2}), degree, material(MaterialSpec::Model::linear), {});
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(m.num_free());
  MechanicalSystem corot(with_material(m, MaterialSpec::Model::corotational), options(), zero);
  MechanicalSystem linear(m, options(), zero);
  const Eigen::Matrix3d Q = bbfem_test::random_rotation(11);
  double previous = 0;
  for (double distance : {0.0, 10.0, 1000.0}) {
    const Eigen::VectorXd u = rigid_motion(m, Q, Vec3(distance, 0.5, -0.2));
    Eigen::VectorXd f;
    corot.internal_force(u, f);
    const double scale = corot.internal_force_scale(u);
    std::printf("p = %d, rigid motion %g m away: |f| %.3g, scale %.3g, ratio %.2g\n", degree, distance, f.norm(),
                scale, f.norm() / scale);
    EXPECT_LT(f.norm(), 1e-15 * scale);
    EXPECT_GT(scale, previous);
    previous = scale;
  }
  const Eigen::VectorXd stretch = rigid_motion(m, 1.01 * Eigen::Matrix3d::Identity(), Vec3::Zero());
  Eigen::VectorXd f;
  linear.internal_force(stretch, f);
  EXPECT_GE(linear.internal_force_scale(stretch), f.norm());
  EXPECT_EQ(linear.internal_force_scale(zero), 0);
}

TEST(MechanicalSystem, SemidefiniteTangentOfEachConfiguration) {
  // What the one-solve schemes use (semidefinite_tangent), and the
  // per-call tangent: exact -> semidefinite (consistent) or warped (paper).
  const Model m = make_model(box_mesh(Vec3(1, 1, 1), {1, 1, 1}), 2, material(MaterialSpec::Model::corotational), {});
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(m.num_free());
  const Model paper = testing::with_material(m, MaterialSpec::Model::corotational, CorotationForce::paper);
  for (CorotationTangent t : {CorotationTangent::exact, CorotationTangent::warped, CorotationTangent::projected}) {
    MechanicalOptions o;
    o.tangent = t;
    MechanicalSystem s(m, o, zero);
    EXPECT_EQ(s.semidefinite_tangent(), t == CorotationTangent::exact ? CorotationTangent::semidefinite : t);
  }
  MechanicalSystem p(paper, MechanicalOptions{}, zero);
  EXPECT_EQ(p.semidefinite_tangent(), CorotationTangent::warped);
  Eigen::VectorXd f;
  CscMatrix K;
  EXPECT_THROW(p.internal_force_and_tangent(zero, f, K, CorotationTangent::semidefinite), InputError);
  // Inverted (z scaled by -0.5): semidefinite = warped there, unlike exact.
  Eigen::VectorXd u_full(3 * m.space.num_control_points());
  for (int k = 0; k < m.space.num_control_points(); ++k)
    u_full.segment<3>(3 * k) = Vec3(0, 0, -1.5 * (m.space.rest_positions[k].z() - 0.5));
  const Eigen::VectorXd u = restrict_to_free(m, u_full);
  MechanicalSystem s(m, MechanicalOptions{}, zero);
  CscMatrix Ks, Kw, Ke;
  s.internal_force_and_tangent(u, f, Ks, CorotationTangent::semidefinite);
  s.internal_force_and_tangent(u, f, Kw, CorotationTangent::warped);
  s.internal_force_and_tangent(u, f, Ke);
  EXPECT_EQ(s.counters().last_inverted, m.mesh.num_tets());
  EXPECT_LT((Ks.to_dense() - Kw.to_dense()).norm(), 1e-15 * Kw.to_dense().norm());
  EXPECT_GT((Ke.to_dense() - Kw.to_dense()).norm(), 1e-3 * Kw.to_dense().norm());
}

// Regression: the material is chosen once, in the MaterialSpec given to
// make_model. A system built with default options from a corotational
// model is corotational (a rigid rotation costs no force, and the element
// rotations are refreshed), however the model reaches it: by value from a
// temporary (which the system then owns: no dangling reference) or shared.
TEST_P(RigidMotion, CorotationalMaterialChosenOnceGivesCorotationalForces) {
  const int degree = GetParam();
  const auto make = [&] {
    return make_model(box_mesh(Vec3(1, 0.4, 0.3), {3, 2, 2}), degree, material(MaterialSpec::Model::corotational), {});
  };
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(make().num_free());
  MechanicalSystem owned(make(), MechanicalOptions{}, zero);
  MechanicalSystem shared(std::make_shared<const Model>(make()), MechanicalOptions{}, zero);
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(1.2, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::VectorXd u = rigid_motion(owned.model(), Q, Vec3(0.3, -2, 5));
  const Eigen::VectorXd stretch = rigid_motion(owned.model(), 1.01 * Eigen::Matrix3d::Identity(), Vec3::Zero());
  for (MechanicalSystem* s : {&owned, &shared}) {
    EXPECT_FALSE(s->is_linear());
    EXPECT_TRUE(s->symmetric_tangent());
    Eigen::VectorXd f_rigid, f_stretch;
    s->internal_force(stretch, f_stretch);
    s->internal_force(u, f_rigid);
    ASSERT_GT(f_stretch.norm(), 0);
    EXPECT_LT(f_rigid.norm(), 1e-10 * f_stretch.norm());
    EXPECT_EQ(s->counters().rotation_updates, 2);
  }
}

TEST(MechanicalSystem, RefusesInputItCannotUse) {
  const Model m = make_model(box_mesh(Vec3(1, 1, 1), {1, 1, 1}), 1, material(MaterialSpec::Model::corotational), {});
  MechanicalOptions negative;
  negative.damping_mass = -1;
  EXPECT_THROW(MechanicalSystem(m, negative, Eigen::VectorXd::Zero(m.num_free())), InputError);
  EXPECT_THROW(MechanicalSystem(m, MechanicalOptions{}, Eigen::VectorXd::Zero(3)), InputError);
  MechanicalOptions projected;
  projected.tangent = CorotationTangent::projected;
  EXPECT_THROW(MechanicalSystem(testing::with_material(m, MaterialSpec::Model::corotational, CorotationForce::paper),
                                projected, Eigen::VectorXd::Zero(m.num_free())),
               InputError);
  EXPECT_THROW(MechanicalSystem(std::shared_ptr<const Model>(), MechanicalOptions{}, Eigen::VectorXd()), InputError);
}

TEST_P(RigidMotion, TangentsAgainstFiniteDifferencesOfTheGlobalForce) {
  const int degree = GetParam();
  FixedSpec wall;
  wall.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
  const Model m = make_model(box_mesh(Vec3(1, 0.3, 0.3), {3, 1, 1}), degree, material(MaterialSpec::Model::linear), {wall});
  // A large bend-and-twist deformation with noise.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> noise(-0.02, 0.02);
  Eigen::VectorXd u_full(3 * m.space.num_control_points());
  for (int n = 0; n < m.space.num_control_points(); ++n) {
    const Vec3& X = m.space.rest_positions[n];
    const Eigen::Matrix3d Q = Eigen::AngleAxisd(1.2 * X.x(), Vec3(0.3, 1, 0.5).normalized()).toRotationMatrix();
    u_full.segment<3>(3 * n) = Q * X - X + Vec3(noise(rng), noise(rng), noise(rng));
  }
  const Eigen::VectorXd u = restrict_to_free(m, u_full);
  for (bool exact : {false, true}) {
    MechanicalSystem s(with_material(m, MaterialSpec::Model::corotational), options(exact), Eigen::VectorXd::Zero(m.num_free()));
    Eigen::VectorXd f, fp, fm;
    CscMatrix K;
    s.internal_force_and_tangent(u, f, K);
    const Eigen::MatrixXd Kd = K.to_dense();
    Eigen::MatrixXd fd(m.num_free(), m.num_free());
    const double h = 1e-6;
    for (int j = 0; j < m.num_free(); ++j) {
      Eigen::VectorXd up = u, um = u;
      up[j] += h;
      um[j] -= h;
      s.internal_force(up, fp);
      s.internal_force(um, fm);
      fd.col(j) = (fp - fm) / (2 * h);
    }
    const double err = (Kd - fd).norm() / fd.norm();
    std::printf("degree %d, %s tangent: ||K - K_fd|| / ||K_fd|| = %.2e\n", degree, exact ? "exact" : "warped", err);
    if (exact) EXPECT_LT(err, 1e-6);
    else EXPECT_GT(err, 1e-3);  // the warped tangent drops the dR/dx terms
  }
}

INSTANTIATE_TEST_SUITE_P(Degrees, RigidMotion, ::testing::Values(1, 2));

TEST(MechanicalSystem, EffectiveMatrixAndRayleighDamping) {
  FixedSpec wall;
  wall.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
  const Model m = make_model(box_mesh(Vec3(1, 0.3, 0.3), {2, 1, 1}), 2, material(MaterialSpec::Model::linear), {wall});
  MechanicalOptions o = options();
  o.damping_mass = 0.7;
  o.damping_stiffness = 0.01;
  MechanicalSystem s(with_material(m, MaterialSpec::Model::corotational), o, Eigen::VectorXd::Zero(m.num_free()));
  CscMatrix K_rest, A, K;
  assemble_stiffness(m, K_rest);
  const Eigen::MatrixXd M = s.mass().to_dense();
  const Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(m.num_free(), -1, 1);
  Eigen::VectorXd f, Dv;
  // At rest the corotated damping stiffness is the rest stiffness.
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(m.num_free());
  s.internal_force_and_tangent(zero, f, K);
  s.effective_matrix(2.0, 3.0, 5.0, K, A);
  const Eigen::MatrixXd D0 = 0.7 * M + 0.01 * K_rest.to_dense();
  EXPECT_LT((A.to_dense() - (2 * M + 3 * D0 + 5 * K.to_dense())).norm(), 1e-12 * A.to_dense().norm());
  s.damping_force(zero, v, Dv);
  EXPECT_LT((Dv - D0 * v).norm(), 1e-12 * (D0 * v).norm());
  // Deformed: D(u) of the effective matrix is the matrix of the damping
  // force at the same u, and differs from the rest one.
  const Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(m.num_free(), 0.0, 0.05);
  s.internal_force_and_tangent(u, f, K);
  s.effective_matrix(0.0, 1.0, 0.0, K, A);
  const Eigen::MatrixXd D = A.to_dense();
  EXPECT_LT((D - D.transpose()).norm(), 1e-13 * D.norm());
  s.damping_force(u, v, Dv);
  EXPECT_LT((Dv - D * v).norm(), 1e-12 * (D * v).norm());
  EXPECT_GT((D - D0).norm(), 1e-4 * D0.norm());
  // residual r = M a + D(u) v + f(u) - f_ext
  Eigen::VectorXd r;
  const Eigen::VectorXd a = Eigen::VectorXd::Ones(m.num_free());
  s.residual(u, v, a, r);
  EXPECT_LT((r - (M * a + D * v + f)).norm(), 1e-12 * r.norm());
}

TEST(MechanicalSystem, CorotatedStiffnessDampingSparesRigidMotion) {
  // A free P2 body turned by 100 degrees and deformed, moving rigidly: the
  // stiffness-damping force vanishes for the corotational material at any
  // rotation, while the rest stiffness would damp the rotation.
  const Model m = make_model(box_mesh(Vec3(1, 0.3, 0.2), {2, 1, 1}), 2, material(MaterialSpec::Model::linear), {});
  MechanicalOptions o = options();
  o.damping_stiffness = 0.01;
  MechanicalSystem s(with_material(m, MaterialSpec::Model::corotational), o, Eigen::VectorXd::Zero(m.num_free()));
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(1.75, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3 omega(0.3, -2.0, 1.1), vt(0.5, 0.1, -0.2);
  Eigen::VectorXd u = rigid_motion(m, Q, Vec3(0.2, 0.3, 0.4)), v(m.num_free());
  for (int n = 0; n < m.space.num_control_points(); ++n)
    v.segment<3>(3 * n) = vt + omega.cross(m.space.rest_positions[n] + u.segment<3>(3 * n));
  Eigen::VectorXd Dv;
  s.damping_force(u, v, Dv);
  CscMatrix K_rest;
  assemble_stiffness(m, K_rest);
  Eigen::VectorXd Kv;
  K_rest.multiply(v, Kv);
  std::printf("rigid velocity: |D(u) v| = %.2e, |beta K_rest v| = %.2e\n", Dv.norm(), 0.01 * Kv.norm());
  EXPECT_LT(Dv.norm(), 1e-12 * 0.01 * Kv.norm());
  EXPECT_LT(std::abs(s.dissipation_power(u, v)), 1e-12 * 0.01 * std::abs(v.dot(Kv)));
  // A deformation rate is damped.
  const Eigen::VectorXd w = Eigen::VectorXd::LinSpaced(m.num_free(), -1, 1);
  EXPECT_GT(s.dissipation_power(u, w), 0.0);
}

TEST(MechanicalSystem, LinearMaterialNeedsNoElementData) {
  const Model m = make_model(box_mesh(Vec3(1, 1, 1), {1, 1, 1}), 2, material(MaterialSpec::Model::linear), {});
  MechanicalSystem s(m, options(), Eigen::VectorXd::Zero(m.num_free()));
  CscMatrix K_rest, K;
  assemble_stiffness(m, K_rest);
  Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(m.num_free(), 0, 0.1), f, Ku;
  s.internal_force_and_tangent(u, f, K);
  K_rest.multiply(u, Ku);
  EXPECT_LT((f - Ku).norm(), 1e-12 * Ku.norm());
  EXPECT_EQ(K.values, K_rest.values);
  EXPECT_NEAR(s.elastic_energy(u), 0.5 * u.dot(Ku), 1e-12 * u.dot(Ku));
}

}  // namespace
}  // namespace bbfem
