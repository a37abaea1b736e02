// Static cantilever under an end load against Timoshenko beam theory.
#include <bbfem/fem/boundary.hpp>
#include <bbfem/fem/probe.hpp>
#include <bbfem/fem/static_solver.hpp>

#include "model_fixtures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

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
      if (m.space.rest_positions[n].x() < 1 - 1e-9) {
        EXPECT_EQ(f.segment<3>(3 * n).norm(), 0.0);
      }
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
    if (previous > 0) {
      EXPECT_LT(difference, 0.2 * previous);  // first order in the load
    }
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

namespace bbfem {
namespace {

// Load stepping on a slender cantilever: L = 1, 0.02 x 0.02, E = 1e9,
// nu = 0, P2 20 x 1 x 1 cells, clamped at x = 0, a dead tip load of
// k = P L^2 / EI (the elastica beam of test_elastica, which checks its
// equilibria against Mattiasson's values).
struct SlenderBeam {
  static constexpr double kBendingStiffness = 1e9 * 0.02 * 0.02 * 0.02 * 0.02 / 12;
  std::shared_ptr<const Model> model;
  Eigen::VectorXd unit_load;  // 1 N in -z over the end face, free DOFs
  SlenderBeam() {
    MaterialSpec mat;
    mat.model = MaterialSpec::Model::corotational;
    mat.young = 1e9;
    mat.poisson = 0;
    FixedSpec clamp;
    clamp.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
    Model m = make_model(box_mesh(Vec3(1, 0.02, 0.02), {20, 1, 1}), 2, mat, {clamp});
    LoadSpec load;
    load.box = {Vec3(1 - 1e-9, -1, -1), Vec3(1 + 1e-9, 1, 1)};
    load.total_force = Vec3(0, 0, -1);
    unit_load = restrict_to_free(m, traction_load(m, boundary_faces(m.mesh), load, 0));
    model = std::make_shared<const Model>(std::move(m));
  }
  Eigen::VectorXd load(double k) const { return k * kBendingStiffness * unit_load; }
};

// Small loads: the corotational equilibrium is the linear one up to terms
// of second order in the load (the tip's axial shortening, the stiffening
// of the bent beam), so ||u_corot - u_lin|| falls 4-fold per halving of the
// load; relative to ||u_lin|| it falls 2-fold.
TEST(StaticLoadStepping, SmallLoadsGiveTheLinearAnswerToSecondOrder) {
  const SlenderBeam beam;
  const Model linear = testing::with_material(*beam.model, MaterialSpec::Model::linear);
  auto klu = make_klu_solver();
  const Eigen::VectorXd u_unit = solve_linear_static(linear, beam.unit_load, *klu).u;

  // The linear material through solve_static: one solve whatever load_steps says.
  StaticOptions options;
  options.load_steps = 10;
  MechanicalSystem lin(linear, MechanicalOptions{}, beam.load(0.01));
  const StaticResult l = solve_static(lin, *make_klu_solver(), options);
  EXPECT_EQ(l.newton_iterations, 1);
  EXPECT_EQ(l.load_steps, 1);
  EXPECT_EQ(l.linear_setups, 1);
  EXPECT_LT((l.u - beam.load(0.01).norm() / beam.unit_load.norm() * u_unit).norm(), 1e-12 * l.u.norm());

  // k = 0.04: tip deflection 1.3 % of L (the linear P L^3 / 3EI).
  std::vector<double> differences;
  for (double k : {0.04, 0.02, 0.01}) {
    MechanicalSystem corot(beam.model, MechanicalOptions{}, beam.load(k));
    const StaticResult c = solve_static(corot, *make_klu_solver());
    const Eigen::VectorXd u_lin = k * SlenderBeam::kBendingStiffness * u_unit;
    differences.push_back((c.u - u_lin).norm());
    std::printf("k = %g: |u_corot - u_lin| = %.4e (relative %.4e), %d Newton iterations, relative residual %.1e\n",
                k, differences.back(), differences.back() / u_lin.norm(), c.newton_iterations, c.relative_residual);
    EXPECT_EQ(c.load_steps, 1);
    EXPECT_EQ(c.load_step_cuts, 0);
    EXPECT_LT(c.relative_residual, 1e-6);
  }
  for (std::size_t i = 1; i < differences.size(); ++i) {
    const double order = std::log2(differences[i - 1] / differences[i]);
    std::printf("measured order in the load: %.3f\n", order);
    EXPECT_NEAR(order, 2.0, 0.05);
  }
}

/// The load factors of the accepted increments.
std::vector<double> load_factors(const StaticResult& r) {
  std::vector<double> lambdas;
  for (const LoadStep& s : r.steps) lambdas.push_back(s.load_factor);
  return lambdas;
}

// k = 5 (tip slope 70 degrees): in one increment Newton needs about 34
// iterations; with at most 15 an increment of half the load fails, and
// cutting finds increments it can take. The nominal load factors 1/2 and 1
// are always reached; every accepted increment is 1/(N 2^d) of the load,
// so there are N + cuts of them; after the cuts the increment grows back.
TEST(StaticLoadStepping, FailedIncrementsAreCutAndTheSizeGrowsBack) {
  const SlenderBeam beam;
  MechanicalSystem reference_system(beam.model, MechanicalOptions{}, beam.load(5));
  const StaticResult reference = solve_static(reference_system, *make_klu_solver());
  EXPECT_EQ(reference.load_step_cuts, 0);

  StaticOptions options;
  options.load_steps = 2;
  options.newton.max_iterations = 15;
  int observed = 0;
  options.observer = [&](const LoadStep& step, const Eigen::VectorXd& u) {
    ++observed;
    EXPECT_GT(u.norm(), 0);
    EXPECT_GT(step.newton_iterations, 0);
  };
  MechanicalSystem system(beam.model, MechanicalOptions{}, beam.load(5));
  const StaticResult r = solve_static(system, *make_klu_solver(), options);
  const std::vector<double> lambdas = load_factors(r);
  std::printf("load factors:");
  for (double l : lambdas) std::printf(" %g", l);
  std::printf("\n%d cuts, %d Newton iterations (%d in the accepted increments), reference: %d in one increment\n",
              r.load_step_cuts, r.newton_iterations, [&] {
                int n = 0;
                for (const LoadStep& s : r.steps) n += s.newton_iterations;
                return n;
              }(), reference.newton_iterations);
  EXPECT_GE(r.load_step_cuts, 1);
  EXPECT_EQ(r.load_steps, options.load_steps + r.load_step_cuts);
  ASSERT_EQ(static_cast<int>(lambdas.size()), r.load_steps);
  EXPECT_EQ(observed, r.load_steps);
  EXPECT_EQ(r.load_factor, 1.0);
  EXPECT_EQ(lambdas.back(), 1.0);
  EXPECT_NE(std::find(lambdas.begin(), lambdas.end(), 0.5), lambdas.end());
  double previous = 0, smallest = 1;
  for (double l : lambdas) {
    const double increment = l - previous;
    const double levels = std::log2(1.0 / (options.load_steps * increment));  // the cut depth d
    EXPECT_NEAR(levels, std::round(levels), 1e-12) << l;
    EXPECT_LE(levels, options.max_cuts + 1e-12);
    smallest = std::min(smallest, increment);
    previous = l;
  }
  EXPECT_GT(lambdas.back() - lambdas[lambdas.size() - 2], smallest);  // grown back
  int accepted = 0;
  for (const LoadStep& s : r.steps) {
    EXPECT_LE(s.newton_iterations, options.newton.max_iterations);
    accepted += s.newton_iterations;
  }
  EXPECT_GT(r.newton_iterations, accepted);  // the failed attempts count too
  EXPECT_GT(r.linear_setups, r.load_steps);
  // The same equilibrium as the one-increment solve.
  EXPECT_LT((r.u - reference.u).norm(), 1e-7 * reference.u.norm());
  EXPECT_LT(r.relative_residual, 1e-8);
}

// An increment that fails at the smallest increment ends the solve with a
// SolverError naming the load factor reached; the error carries that
// equilibrium and the counters. The warped tangent (R K R^T, no geometric
// stiffness) makes Newton converge linearly, the slower the more the beam
// bends: with 20 iterations and one cut allowed, k = 1 in 4 load steps
// fails after the first ones (measured: at load factor 0.25).
TEST(StaticLoadStepping, FailureNamesTheLoadFactorReached) {
  const SlenderBeam beam;
  StaticOptions options;
  options.load_steps = 4;
  options.max_cuts = 1;
  options.newton.max_iterations = 20;
  MechanicalOptions warped;
  warped.tangent = CorotationTangent::warped;
  MechanicalSystem system(beam.model, warped, beam.load(1));
  try {
    solve_static(system, *make_klu_solver(), options);
    FAIL() << "expected a StaticSolveError";
  } catch (const StaticSolveError& e) {
    const StaticResult& r = e.result();
    const std::string message = e.what();
    std::printf("%s\n", message.c_str());
    EXPECT_GT(r.load_factor, 0);
    EXPECT_LT(r.load_factor, 1);
    ASSERT_EQ(static_cast<int>(r.steps.size()), r.load_steps);
    ASSERT_FALSE(r.steps.empty());
    EXPECT_EQ(r.steps.back().load_factor, r.load_factor);
    std::ostringstream reached;
    reached << "reached load factor " << r.load_factor << " of 1";
    EXPECT_NE(message.find(reached.str()), std::string::npos) << message;
    EXPECT_NE(message.find("max_cuts 1"), std::string::npos) << message;
    EXPECT_NE(message.find("Newton did not converge"), std::string::npos) << message;  // the cause
    EXPECT_GE(r.load_step_cuts, 1);
    // u is the equilibrium at the load factor reached.
    Eigen::VectorXd f;
    system.internal_force(r.u, f);
    const Eigen::VectorXd residual = f - r.load_factor * beam.load(1);
    EXPECT_LT(residual.norm(), 1e-6 * beam.load(1).norm());
    EXPECT_NEAR(residual.norm(), r.residual_norm, 1e-12 * beam.load(1).norm());
  } catch (const SolverError& e) {
    FAIL() << "a SolverError that is not a StaticSolveError: " << e.what();
  }
  StaticOptions bad;
  bad.load_steps = 0;
  EXPECT_THROW(solve_static(system, *make_klu_solver(), bad), InputError);
  bad.load_steps = 1;
  bad.max_cuts = -1;
  EXPECT_THROW(solve_static(system, *make_klu_solver(), bad), InputError);
}

}  // namespace
}  // namespace bbfem
