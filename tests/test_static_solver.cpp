// Static cantilever under an end load against Timoshenko beam theory.
#include <bbfem/fem/boundary.hpp>
#include <bbfem/fem/probe.hpp>
#include <bbfem/fem/static_solver.hpp>

#include <gtest/gtest.h>

#include <cstdio>

namespace bbfem {
namespace {

// L = 1, 0.1 x 0.1 section, E = 1e7, nu = 0.3, clamped at x = 0, total end
// load P = 10 N downward as a traction on the end face.
double tip_deflection(int degree) {
  MaterialSpec mat;
  mat.young = 1e7;
  mat.poisson = 0.3;
  FixedSpec clamp;
  clamp.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
  Model m = make_model(box_mesh(Vec3(1, 0.1, 0.1), {20, 2, 2}), degree, mat, {clamp});
  LoadSpec load;
  load.box = {Vec3(1 - 1e-9, -1, -1), Vec3(1 + 1e-9, 1, 1)};
  load.total_force = Vec3(0, 0, -10);
  const Eigen::VectorXd f = restrict_to_free(m, traction_load(m, boundary_faces(m.mesh), load, 0));
  auto klu = make_klu_solver();
  const StaticResult r = solve_linear_static(m, f, *klu);
  EXPECT_LT(r.relative_residual, 1e-10);
  const auto tip = locate_point(m.mesh, Vec3(1, 0.05, 0.05));
  EXPECT_TRUE(tip.has_value());
  return -evaluate_field(m, *tip, expand_from_free(m, r.u)).z();
}

double timoshenko() {
  // delta = P L^3 / (3 E I) + P L / (kappa G A), kappa = 5/6.
  const double E = 1e7, nu = 0.3, G = E / (2 * (1 + nu)), b = 0.1, A = b * b, I = b * b * b * b / 12;
  const double P = 10, L = 1, kappa = 5.0 / 6.0;
  return P * L * L * L / (3 * E * I) + P * L / (kappa * G * A);
}

TEST(StaticCantilever, P2MatchesTimoshenkoAndP1Locks) {
  const double ref = timoshenko();
  const double e2 = std::abs(tip_deflection(2) - ref) / ref;
  const double e1 = std::abs(tip_deflection(1) - ref) / ref;
  std::printf("Timoshenko tip deflection %.6g; relative error P2 %.4f, P1 %.4f (ratio %.1f)\n", ref,
              e2, e1, e1 / e2);
  // Measured: P2 1.11 %, P1 49.6 %, ratio 44.6; bounds 1.3 % and a ratio of 35.
  EXPECT_LT(e2, 0.013);
  EXPECT_GT(e1, 35 * e2);
}

TEST(StaticCantilever, TractionLoadSumsToTheTotalForce) {
  for (int degree : {1, 2}) {
    Model m = make_model(box_mesh(Vec3(1, 0.1, 0.1), {4, 2, 2}), degree, MaterialSpec{}, {});
    LoadSpec load;
    load.box = {Vec3(1 - 1e-9, -1, -1), Vec3(1 + 1e-9, 1, 1)};
    load.total_force = Vec3(1, -2, 3);
    const Eigen::VectorXd f = traction_load(m, boundary_faces(m.mesh), load, 0);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int n = 0; n < m.space.num_control_points(); ++n) sum += f.segment<3>(3 * n);
    EXPECT_LT((sum - load.total_force).norm(), 1e-13);
    // Only control points on the end face are loaded.
    for (int n = 0; n < m.space.num_control_points(); ++n)
      if (m.space.rest_positions[n].x() < 1 - 1e-9) EXPECT_EQ(f.segment<3>(3 * n).norm(), 0.0);
  }
}

TEST(StaticCantilever, EmptyLoadRegionIsAnError) {
  Model m = make_model(box_mesh(Vec3(1, 1, 1), {1, 1, 1}), 2, MaterialSpec{}, {});
  LoadSpec load;
  load.box = {Vec3(5, 5, 5), Vec3(6, 6, 6)};
  EXPECT_THROW(
      {
        try {
          traction_load(m, boundary_faces(m.mesh), load, 3, "s.json");
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find("s.json: loads[3]"), std::string::npos);
          throw;
        }
      },
      std::runtime_error);
}

}  // namespace
}  // namespace bbfem

namespace bbfem {
namespace {

// The static solve through the shared Newton solver on a mechanical system:
// one solve for a linear material (the same u as solve_linear_static, to
// round-off); for a corotational one, a small load gives the linear answer
// (to first order in the load: the relative difference shrinks with it) and
// a large one converges quadratically to an equilibrium whose residual is at
// round-off.
TEST(StaticSolve, ThroughTheSharedNewtonSolver) {
  MaterialSpec mat;
  mat.young = 1e7;
  mat.poisson = 0.3;
  FixedSpec clamp;
  clamp.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
  const Model linear = make_model(box_mesh(Vec3(1, 0.1, 0.1), {10, 1, 1}), 2, mat, {clamp});
  LoadSpec load;
  load.box = {Vec3(1 - 1e-9, -1, -1), Vec3(1 + 1e-9, 1, 1)};
  load.total_force = Vec3(0, 0, -1);
  const Eigen::VectorXd f = restrict_to_free(linear, traction_load(linear, boundary_faces(linear.mesh), load, 0));
  auto klu = make_klu_solver();
  const StaticResult reference = solve_linear_static(linear, f, *klu);

  MechanicalSystem lin(linear, MechanicalOptions{}, f);
  const StaticResult r = solve_static(lin, *make_klu_solver());
  EXPECT_EQ(r.newton_iterations, 1);
  EXPECT_LT((r.u - reference.u).norm(), 1e-12 * reference.u.norm());

  Model corotational_model = linear;
  corotational_model.material.model = MaterialSpec::Model::corotational;
  auto shared = std::make_shared<const Model>(std::move(corotational_model));
  // The corotational force has a round-off floor of about eps |K0| |X|
  // (u = R^T x - X cancels positions of order 1 m), 1e-10 N here: a small
  // load's relative tolerance must stay above floor / |f|.
  double previous = 0;
  StaticOptions loose;
  loose.newton.tol = 1e-6;
  for (double scale : {1e-2, 1e-3}) {
    MechanicalSystem corot(shared, MechanicalOptions{}, scale * f);
    const StaticResult c = solve_static(corot, *make_klu_solver(), loose);
    const double difference = (c.u - scale * reference.u).norm() / (scale * reference.u.norm());
    std::printf("load x %g: corotational vs linear %.3g, %d Newton iterations\n", scale, difference,
                c.newton_iterations);
    if (previous > 0) EXPECT_LT(difference, 0.2 * previous);  // first order in the load
    previous = difference;
  }
  // 200 x the load: a linear tip deflection of 0.8 L, large rotations, in
  // one load step: the energy line search keeps the full Newton steps.
  MechanicalSystem bent(shared, MechanicalOptions{}, 200 * f);
  StaticOptions one_step;
  one_step.newton.tol = 1e-9;
  one_step.newton.max_iterations = 40;
  const StaticResult big = solve_static(bent, *make_klu_solver(), one_step);
  std::printf("load x 200: %d Newton iterations, relative residual %.3g\n", big.newton_iterations,
              big.relative_residual);
  EXPECT_LT(big.relative_residual, 1e-8);
  EXPECT_GT(big.newton_iterations, 2);
}

}  // namespace
}  // namespace bbfem
