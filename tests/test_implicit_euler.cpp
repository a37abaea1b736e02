// Fixed-step implicit Euler on corotational P2 meshes: the linearized scheme
// against its formula and the first full-Newton iteration, Newton's
// convergence rate, energy decay, inversion recovery, and a spinning bar;
// Newton that recovers: a stiff body near equilibrium converges on its
// round-off, inverted and mirrored starts recover by step cutting and the
// linearized fallback, and the linearized scheme stays bounded from them.
#include "model_fixtures.hpp"
#include <bbfem/fem/static_solver.hpp>
#include <bbfem/integrators/implicit_euler.hpp>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <numeric>

namespace bbfem {
namespace {

MaterialSpec rubber() {
  MaterialSpec m;
  m.model = MaterialSpec::Model::corotational;
  m.young = 1e5;
  m.poisson = 0.3;
  m.density = 1000;
  return m;
}

MechanicalOptions corotational(bool exact, double damping = 0.0) {
  MechanicalOptions o;
  o.tangent = exact ? bbfem::CorotationTangent::exact : bbfem::CorotationTangent::warped;
  o.damping_mass = damping;
  return o;
}

/// Implicit Euler's leading options, set by member (a braced list that stops
/// before the last members trips -Wmissing-field-initializers).
ImplicitEulerOptions euler_options(double dt, bool full_newton, double tol, int max_iterations,
                                   const StepControl& control = {}) {
  ImplicitEulerOptions o;
  o.dt = dt;
  o.full_newton = full_newton;
  o.tol = tol;
  o.max_iterations = max_iterations;
  o.control = control;
  return o;
}

/// A cantilever 1 x 0.2 x 0.2 clamped at x = 0, P2.
struct Cantilever {
  Model model;
  Eigen::VectorXd gravity;
  Cantilever() {
    FixedSpec wall;
    wall.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
    MaterialSpec mat = rubber();
    mat.young = 1e6;  // static sag about 0.4 L under gravity: large rotations
    model = make_model(box_mesh(Vec3(1, 0.2, 0.2), {4, 1, 1}), 2, mat, {wall});
    gravity = restrict_to_free(model, gravity_load(model, Vec3(0, 0, -9.81)));
  }
};

TEST(ImplicitEuler, LinearizedIsEquation2111AndTheFirstFullNewtonIteration) {
  Cantilever c;
  const double h = 0.02;
  MechanicalSystem s(c.model, corotational(true), c.gravity);
  const int n = s.size();
  // Start moving: a smooth velocity field (the bar swinging down and
  // twisting), so that the step is large but Newton's full step is good.
  Eigen::VectorXd v_full(3 * c.model.space.num_control_points());
  for (int k = 0; k < c.model.space.num_control_points(); ++k) {
    const Vec3& X = c.model.space.rest_positions[k];
    v_full.segment<3>(3 * k) = Vec3(0.3, 0.2, -0.5).cross(X) * X.x();
  }
  Eigen::VectorXd u0 = Eigen::VectorXd::Zero(n), v0 = restrict_to_free(c.model, v_full);
  // Eq. (2.111): (M + h D + h^2 K) dv = h (f_ext - f(u) - D v) - h^2 K v, with D = 0.
  Eigen::VectorXd f;
  CscMatrix K, A;
  s.internal_force_and_tangent(u0, f, K);
  s.effective_matrix(1, h, h * h, K, A);
  Eigen::VectorXd Kv;
  K.multiply(v0, Kv);
  const Eigen::VectorXd dv = A.to_dense().lu().solve(h * (s.external_force() - f) - h * h * Kv);

  ImplicitEuler lin(s, euler_options(h, false, 1e-8, 20));
  Eigen::VectorXd u1 = u0, v1 = v0;
  lin.step(u1, v1);
  EXPECT_LT((v1 - (v0 + dv)).norm(), 1e-10 * dv.norm());
  EXPECT_LT((u1 - h * (v0 + dv)).norm(), 1e-10 * h * dv.norm());

  // Full Newton stopped after its first iteration (tol just under 1) takes
  // the same step (its line search accepts the full step when the residual
  // decreases, as it does here).
  ImplicitEuler full(s, euler_options(h, true, 0.999, 20));
  Eigen::VectorXd u2 = u0, v2 = v0;
  full.step(u2, v2);
  ASSERT_EQ(full.stats().iterations_per_step.back(), 1);
  EXPECT_LT((v2 - v1).norm(), 1e-10 * v1.norm());
}

TEST(ImplicitEuler, FullNewtonConvergesQuadraticallyWithTheExactTangent) {
  std::size_t exact_iterations = 0;
  for (bool exact : {true, false}) {
    Cantilever c;
    MechanicalSystem s(c.model, corotational(exact), c.gravity);
    // The tangent's own convergence needs a matrix at every iteration.
    ImplicitEulerOptions o = euler_options(0.01, true, 1e-12, 30);
    o.lag_ratio = 0;
    ImplicitEuler euler(s, o);
    Eigen::VectorXd u = Eigen::VectorXd::Zero(s.size()), v = u;
    for (int k = 0; k < 10; ++k) euler.step(u, v);
    const std::vector<double>& r = euler.stats().last_residuals;
    std::printf("%s tangent, residuals of step 10:", exact ? "exact" : "warped");
    for (double x : r) std::printf(" %.2e", x / r[0]);
    std::printf("\n  ratios r_k+1 / r_k^2 (scaled by r_0):");
    for (std::size_t k = 1; k < r.size(); ++k) std::printf(" %.2e", (r[k] / r[0]) / std::pow(r[k - 1] / r[0], 2));
    std::printf("\n  ratios r_k+1 / r_k:");
    for (std::size_t k = 1; k < r.size(); ++k) std::printf(" %.3f", r[k] / r[k - 1]);
    std::printf("\n");
    ASSERT_GE(r.size(), 3u);
    EXPECT_LE(r.back(), 1e-12 * r[0]);
    if (exact) exact_iterations = r.size() - 1;
    if (!exact) {
      // Linear: more iterations than the exact tangent's, and once the
      // residual is small each iteration divides it by a bounded factor
      // instead of squaring it. Measured: 8 iterations against 3; tail ratios
      // r_k+1 / r_k 0.032 to 0.042 (a quadratic method's would be below
      // 1e-2 * 1e-2 there); held to [1e-2, 0.1].
      EXPECT_GT(r.size() - 1, exact_iterations);
      for (std::size_t k = 1; k < r.size(); ++k)
        if (r[k - 1] / r[0] < 1e-2) {
          EXPECT_GT(r[k] / r[k - 1], 1e-2) << "iteration " << k;
          EXPECT_LT(r[k] / r[k - 1], 0.1) << "iteration " << k;
        }
    }
    if (exact) {
      // Quadratic: once the residual is small, each iteration squares it
      // (up to a bounded constant), so it takes few iterations.
      for (std::size_t k = 1; k < r.size(); ++k)
        if (r[k - 1] / r[0] < 1e-2 && r[k] > 1e-14 * r[0]) {
          EXPECT_LT((r[k] / r[0]) / std::pow(r[k - 1] / r[0], 2), 1e3) << "iteration " << k;
        }
      EXPECT_LE(r.size(), 7u);
    }
  }
}

/// Largest deviation of the current shape from the rest shape after the best
/// rigid fit (Kabsch), over all control points.
double shape_error(const Model& m, const Eigen::VectorXd& u_free) {
  const Eigen::VectorXd u = expand_from_free(m, u_free);
  const int nn = m.space.num_control_points();
  Eigen::Matrix3Xd X(3, nn), x(3, nn);
  for (int k = 0; k < nn; ++k) {
    X.col(k) = m.space.rest_positions[k];
    x.col(k) = X.col(k) + u.segment<3>(3 * k);
  }
  const Vec3 cX = X.rowwise().mean(), cx = x.rowwise().mean();
  const Eigen::Matrix3Xd Xc = X.colwise() - cX, xc = x.colwise() - cx;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(xc * Xc.transpose(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1;
    R = U * svd.matrixV().transpose();
  }
  return (xc - R * Xc).colwise().norm().maxCoeff();
}

class InversionRecovery : public ::testing::TestWithParam<double> {};

TEST_P(InversionRecovery, DampedCubeReturnsToItsRestShape) {
  const double z_scale = GetParam();
  const Model m = make_model(box_mesh(Vec3(1, 1, 1), {2, 2, 2}), 2, rubber(), {});
  MechanicalSystem s(testing::with_material(m, MaterialSpec::Model::corotational, CorotationForce::consistent, 0.1),
                     corotational(false, 4.0), Eigen::VectorXd::Zero(m.num_free()));
  // initial.scale = [1, 1, z_scale] about the centroid (0.5, 0.5, 0.5)
  Eigen::VectorXd u_full(3 * m.space.num_control_points());
  for (int k = 0; k < m.space.num_control_points(); ++k) {
    const Vec3 r = m.space.rest_positions[k] - Vec3(0.5, 0.5, 0.5);
    u_full.segment<3>(3 * k) = Vec3(0, 0, (z_scale - 1) * r.z());
  }
  Eigen::VectorXd u = restrict_to_free(m, u_full), v = Eigen::VectorXd::Zero(m.num_free());
  ImplicitEuler euler(s, euler_options(0.01, false, 1e-8, 20));
  std::vector<int> svd_per_step;
  const double e0 = shape_error(m, u);
  for (int step = 0; step < 400; ++step) {
    euler.step(u, v);
    ASSERT_TRUE(u.allFinite() && v.allFinite()) << "step " << step;
    svd_per_step.push_back(s.counters().last_svd_fallbacks);
  }
  const double e = shape_error(m, u);
  std::printf("z scale %g: shape error %.3g -> %.3g; SVD fallbacks first steps %d %d %d, last %d; total %ld\n",
              z_scale, e0, e, svd_per_step[0], svd_per_step[1], svd_per_step[2], svd_per_step.back(),
              s.counters().svd_fallbacks);
  EXPECT_GT(e0, 0.4);
  // Measured 1.31e-10 (inverted) and 8.56e-11 (flattened); bound 5e-10.
  EXPECT_LT(e, 5e-10);
  EXPECT_GT(svd_per_step.front(), 0);
  EXPECT_EQ(svd_per_step.back(), 0);
}

INSTANTIATE_TEST_SUITE_P(Starts, InversionRecovery, ::testing::Values(-0.5, 0.02),
                         [](const auto& info) { return info.param < 0 ? std::string("Inverted") : std::string("Flattened"); });

TEST(ImplicitEuler, UndampedEnergyNeverIncreases) {
  const Model m = make_model(box_mesh(Vec3(1, 0.3, 0.3), {3, 1, 1}), 2, rubber(), {});
  MechanicalSystem s(m, corotational(true), Eigen::VectorXd::Zero(m.num_free()));
  Eigen::VectorXd u_full(3 * m.space.num_control_points());
  for (int k = 0; k < m.space.num_control_points(); ++k) {
    const Vec3& X = m.space.rest_positions[k];
    // Bent into an arc and stretched: far from rest, every mode excited.
    u_full.segment<3>(3 * k) = Vec3(0.1 * X.x(), 0, 0.3 * (X.x() - 0.5) * (X.x() - 0.5));
  }
  Eigen::VectorXd u = restrict_to_free(m, u_full), v = Eigen::VectorXd::Zero(m.num_free());
  ImplicitEuler euler(s, euler_options(0.005, true, 1e-10, 20));
  double previous = s.elastic_energy(u);
  const double e0 = previous;
  for (int step = 0; step < 200; ++step) {
    euler.step(u, v);
    const double energy = s.kinetic_energy(v) + s.elastic_energy(u);
    ASSERT_LE(energy, previous * (1 + 1e-12)) << "step " << step;
    previous = energy;
  }
  std::printf("total energy %.6g -> %.6g after 200 steps\n", e0, previous);
  EXPECT_LT(previous, e0);
}

TEST(ImplicitEuler, SpinningFreeBarKeepsItsLength) {
  MaterialSpec mat = rubber();
  mat.young = 1e7;
  const Model m = make_model(box_mesh(Vec3(1, 0.1, 0.1), {10, 1, 1}), 2, mat, {});
  MechanicalSystem s(m, corotational(false), Eigen::VectorXd::Zero(m.num_free()));
  const Vec3 centre(0.5, 0.05, 0.05), omega(0, 0, 2 * M_PI);  // one turn per second about z
  Eigen::VectorXd v_full(3 * m.space.num_control_points());
  for (int k = 0; k < m.space.num_control_points(); ++k)
    v_full.segment<3>(3 * k) = omega.cross(m.space.rest_positions[k] - centre);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(m.num_free()), v = restrict_to_free(m, v_full);
  // The bar's ends: vertices 0 and 10 at (0, 0, 0) and (1, 0, 0) of the box.
  auto length = [&] {
    const Eigen::VectorXd uf = expand_from_free(m, u);
    return ((m.mesh.vertices[10] + uf.segment<3>(30)) - (m.mesh.vertices[0] + uf.segment<3>(0))).norm();
  };
  ImplicitEuler euler(s, euler_options(0.002, false, 1e-8, 20));
  double worst = 0, angle = 0;
  Vec3 previous_axis = Vec3::UnitX();
  for (int step = 0; step < 1500; ++step) {  // 3 s: about 3 turns less numerical damping
    euler.step(u, v);
    worst = std::max(worst, std::abs(length() - 1.0));
    const Eigen::VectorXd uf = expand_from_free(m, u);
    const Vec3 axis = ((m.mesh.vertices[10] + uf.segment<3>(30)) - (m.mesh.vertices[0] + uf.segment<3>(0))).normalized();
    angle += std::acos(std::clamp(axis.dot(previous_axis), -1.0, 1.0));
    previous_axis = axis;
  }
  std::printf("spinning bar: %.4f turns, worst length change %.3g %%\n", angle / (2 * M_PI), 100 * worst);
  // Measured 2.9972 turns (3 less the numerical damping) and a worst length
  // change of 0.0551 %; bounds 2.99 turns and 0.07 %.
  EXPECT_GT(angle / (2 * M_PI), 2.99);
  EXPECT_LT(worst, 7e-4);
}

/// A damped free cube 1 x 1 x 1 (2 x 2 x 2 cells, P2, E = 1e5) with its
/// initial shape scaled about the centroid (initial.scale).
struct ScaledCube {
  Model model = make_model(box_mesh(Vec3(1, 1, 1), {2, 2, 2}), 2, rubber(), {});
  MechanicalSystem system;
  Eigen::VectorXd u0, zero;
  explicit ScaledCube(const Vec3& scale, CorotationTangent tangent = CorotationTangent::exact)
      : system(model, with_tangent(tangent), Eigen::VectorXd::Zero(model.num_free())) {
    Eigen::VectorXd u_full(3 * model.space.num_control_points());
    for (int k = 0; k < model.space.num_control_points(); ++k) {
      const Vec3 r = model.space.rest_positions[k] - Vec3(0.5, 0.5, 0.5);
      u_full.segment<3>(3 * k) = scale.cwiseProduct(r) - r;
    }
    u0 = restrict_to_free(model, u_full);
    zero = Eigen::VectorXd::Zero(model.num_free());
  }
  static MechanicalOptions with_tangent(CorotationTangent t) {
    MechanicalOptions o;
    o.tangent = t;
    o.damping_mass = 4.0;
    return o;
  }
  long inverted(const Eigen::VectorXd& u) const {
    const std::vector<double> det = system.det_F(u);
    return std::count_if(det.begin(), det.end(), [](double d) { return d <= 0; });
  }
};

/// Steps without cutting or fallback, so that a Newton failure ends the run.
StepControl strict() {
  StepControl c;
  c.max_cuts = 0;
  c.fallback = false;
  return c;
}

TEST(ImplicitEuler, StiffBodyNearEquilibriumConvergesOnItsRoundOff) {
  // A steel cantilever (E = 1e11) under gravity at dt = 0.1 s, 36 periods
  // of its first mode per step: after the first step it sits at
  // equilibrium, where ||g|| falls to its round-off, far above tol ||g_0||
  // (the relative test alone failed: "Newton did not converge in 20
  // iterations (residual 7.2e-09, initial 3.9e-03, tol 1e-08)").
  FixedSpec wall;
  wall.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
  MaterialSpec steel = rubber();
  steel.young = 1e11;
  steel.density = 7800;
  const Model m = make_model(box_mesh(Vec3(1, 0.1, 0.1), {10, 1, 1}), 2, steel, {wall});
  const Eigen::VectorXd g = restrict_to_free(m, gravity_load(m, Vec3(0, 0, -9.81)));
  MechanicalSystem s(m, corotational(true), g);
  ImplicitEulerOptions o = euler_options(0.1, true, 1e-8, 20, strict());
  Eigen::VectorXd u = Eigen::VectorXd::Zero(s.size()), v = u;
  {
    ImplicitEulerOptions relative_only = o;
    relative_only.atol = 0;
    ImplicitEuler euler(s, relative_only);
    Eigen::VectorXd uu = u, vv = v;
    EXPECT_THROW(for (int k = 0; k < 5; ++k) euler.step(uu, vv), IntegrationError);
  }
  ImplicitEuler euler(s, o);
  for (int k = 0; k < 20; ++k) euler.step(u, v);
  const std::vector<int>& its = euler.stats().iterations_per_step;
  std::printf("steel cantilever, dt 0.1: iterations per step");
  for (int i : its) std::printf(" %d", i);
  std::printf("\n");
  EXPECT_LE(*std::max_element(its.begin(), its.end()), 3);
  // It is the static equilibrium (1.2e-4 m of tip deflection).
  MechanicalSystem statics(m, corotational(true), g);
  const StaticResult ref = solve_static(statics, *make_klu_solver());
  const double difference = (u - ref.u).norm() / ref.u.norm();
  std::printf("  |u - u_static| / |u_static| = %.2e (static: %d Newton iterations)\n", difference,
              ref.newton_iterations);
  // Measured 1.7e-6 (the steps after the second take no iteration: their
  // initial residual is round-off); bound 1e-5.
  EXPECT_LT(difference, 1e-5);
}

TEST(ImplicitEuler, InvertedStartRecoversByCutting) {
  // The half-inverted cube with full Newton (a matrix at every iteration) at
  // dt = 0.01: the first step fails, its halves converge, and later steps
  // take the nominal dt. (The lagged matrix takes that first step whole:
  // checked at the end.)
  ScaledCube c(Vec3(1, 1, -0.5));
  const auto every_iteration = [](ImplicitEulerOptions o) {
    o.lag_ratio = 0;
    return o;
  };
  {
    ImplicitEuler euler(c.system, every_iteration(euler_options(0.01, true, 1e-8, 20, strict())));
    State s{0.0, c.u0, c.zero};
    try {
      euler.step_to(s, 0.3);
      FAIL() << "expected the first step to fail";
    } catch (const IntegrationError& e) {
      EXPECT_EQ(e.t(), 0.0);
      EXPECT_EQ(s.t, 0.0);
      EXPECT_EQ(euler.summary().convergence_failures, 1);
    }
  }
  ImplicitEuler euler(c.system, every_iteration(euler_options(0.01, true, 1e-8, 20)));
  State s{0.0, c.u0, c.zero};
  euler.step_to(s, 0.3);
  const IntegratorSummary st = euler.summary();
  std::printf("inverted cube, full Newton, dt 0.01: %ld steps, %ld cuts, %ld fallbacks, %.2f iterations per step\n",
              st.steps, st.step_cuts, st.fallback_steps, double(st.newton_iterations) / st.steps);
  EXPECT_DOUBLE_EQ(s.t, 0.3);
  EXPECT_GE(st.step_cuts, 1);
  EXPECT_EQ(st.fallback_steps, 0);
  EXPECT_EQ(st.convergence_failures, st.step_cuts);
  EXPECT_DOUBLE_EQ(st.last_step, 0.01);
  EXPECT_EQ(c.inverted(s.u), 0);

  // The lagged default recovers too, to the same state within Newton's
  // tolerance's effect on 30 steps.
  ImplicitEuler lagged(c.system, euler_options(0.01, true, 1e-8, 20));
  State l{0.0, c.u0, c.zero};
  lagged.step_to(l, 0.3);
  const IntegratorSummary sl = lagged.summary();
  std::printf("  lagged matrix: %ld steps, %ld cuts, %ld setups for %ld iterations; |u - u_every| / |u| = %.1e\n",
              sl.steps, sl.step_cuts, sl.linear_setups, sl.newton_iterations, (l.u - s.u).norm() / s.u.norm());
  EXPECT_EQ(c.inverted(l.u), 0);
  EXPECT_LT(sl.linear_setups, st.linear_setups);
  EXPECT_LT((l.u - s.u).norm(), 1e-4 * s.u.norm());
}

class MirroredRecovery : public ::testing::TestWithParam<Vec3> {};

TEST_P(MirroredRecovery, FullNewtonAtDt0005CompletesAndRecoversTheShape) {
  // An exact reflection (scale [-1, 1, 1]; a point inversion [-1, -1, -1]
  // is the same up to a rigid rotation and gives the same counts): every
  // element's S has eigenvalues (1, 1, -1), where R is not unique and the
  // consistent force not continuous, so g has no root that Newton finds
  // near w = 0 at any step size (the residual histories are the same at dt
  // and dt / 32). Cut to the floor, such a step is taken by the linearized
  // fallback; a few of them move the elements off that set, and full Newton
  // takes over at the nominal dt. Which way each element unfolds is decided
  // by round-off there, so the run is sensitive to its settings (measured:
  // with max_newton_iterations 8, 12 or 30 it hits the strain bound near
  // t = 0.09 after more fallbacks; it completes with 20, the default, and
  // with 30 and max_step_cuts 8 or 10). A nearly mirrored start ([-1, 1,
  // 0.9]) is smooth: cuts, no fallback, whatever the settings.
  const Vec3 scale = GetParam();
  const bool exact_reflection = scale.cwiseAbs() == Vec3::Ones();
  ScaledCube c(scale);
  const double e0 = shape_error(c.model, c.u0);
  ImplicitEuler euler(c.system, euler_options(0.005, true, 1e-8, 20));
  State s{0.0, c.u0, c.zero};
  std::vector<double> times;
  integrate(euler, s, output_times(0.0, 3.0, 0.25), [&](const State& state, const TimeIntegrator&) {
    times.push_back(state.t);
    return true;
  });
  const IntegratorSummary st = euler.summary();
  const double e = shape_error(c.model, s.u);
  const std::vector<int>& its = euler.stats().iterations_per_step;
  const double late = double(std::accumulate(its.end() - 100, its.end(), 0)) / 100;
  std::printf("scale (%g, %g, %g): shape error %.3g -> %.3g; %ld steps, %ld cuts, %ld fallbacks, %ld convergence "
              "failures, %.2f iterations per step over the last 100\n",
              scale.x(), scale.y(), scale.z(), e0, e, st.steps, st.step_cuts, st.fallback_steps,
              st.convergence_failures, late);
  ASSERT_EQ(times.size(), 13u);
  for (std::size_t k = 0; k < times.size(); ++k) EXPECT_NEAR(times[k], 0.25 * k, 1e-12);
  // Measured: shape error 1 -> 1.3e-5 after 3 s, 26 cuts, 4 fallback steps
  // (exact reflection); 0.95 -> 6.5e-6, 2 cuts (nearly mirrored); 1.9-2.0
  // iterations per step at the end; bounds 1e-4 and 3.
  EXPECT_GT(e0, 0.5);
  EXPECT_LT(e, 1e-4);
  EXPECT_GT(st.step_cuts, 0);
  if (exact_reflection) EXPECT_GT(st.fallback_steps, 0);
  else EXPECT_EQ(st.fallback_steps, 0);
  EXPECT_EQ(c.inverted(s.u), 0);
  EXPECT_DOUBLE_EQ(st.last_step, 0.005);
  EXPECT_LT(late, 3.0);
}

INSTANTIATE_TEST_SUITE_P(Starts, MirroredRecovery, ::testing::Values(Vec3(-1, 1, 1), Vec3(-1, 1, 0.9)),
                         [](const auto& info) {
                           return info.param.z() == 1 ? std::string("Mirrored") : std::string("NearlyMirrored");
                         });

TEST(ImplicitEuler, LinearizedSchemeStaysBoundedFromAMirroredStart) {
  // With the exact Hessian of the mirrored elements (indefinite) the one
  // solve of the linearized scheme throws the cube off; with the system's
  // semidefinite tangent, which the scheme takes, it recovers.
  ScaledCube c(Vec3(-1, 1, 1));
  const double h = 0.005;
  Eigen::VectorXd u = c.u0, v = c.zero, f, Kv, Dv;
  CscMatrix K, A;
  double worst = 0;
  for (int step = 0; step < 20 && u.allFinite(); ++step) {  // Eq. 2.111 with the exact tangent, by hand
    c.system.internal_force_and_tangent(u, f, K);
    c.system.effective_matrix(1, h, h * h, K, A);
    K.multiply(v, Kv);
    c.system.damping_force(u, v, Dv);
    const Eigen::VectorXd dv = A.to_dense().lu().solve(h * (c.system.external_force() - f - Dv) - h * h * Kv);
    v += dv;
    u += h * v;
    worst = std::max(worst, u.cwiseAbs().maxCoeff());
  }
  std::printf("linearized, exact tangent by hand: largest |u| %.3g m in 20 steps\n", worst);
  EXPECT_GT(worst, 10.0);  // a 1 m cube (measured 27.6 m)

  ImplicitEuler euler(c.system, euler_options(h, false, 1e-8, 20));
  EXPECT_EQ(euler.tangent(), CorotationTangent::semidefinite);
  State s{0.0, c.u0, c.zero};
  double largest = 0;
  integrate(euler, s, output_times(0.0, 3.0, 0.05), [&](const State& state, const TimeIntegrator&) {
    largest = std::max(largest, state.u.cwiseAbs().maxCoeff());
    return true;
  });
  const double e = shape_error(c.model, s.u);
  std::printf("linearized, semidefinite tangent: largest |u| %.3g m, shape error after 3 s %.3g\n", largest, e);
  // Measured: largest |u| 1.87 m (the cube turns over), shape error 7.7e-6
  // after 3 s; bounds 2 m and 5e-5.
  EXPECT_LT(largest, 2.0);
  EXPECT_LT(e, 5e-5);
  EXPECT_EQ(c.inverted(s.u), 0);
}

}  // namespace
}  // namespace bbfem
