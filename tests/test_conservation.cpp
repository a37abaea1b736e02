// Conservation of energy and momenta by IDA and ARKODE on a free P2
// corotational body (no clamps, no loads, no gravity).
//
// What holds before time discretization: the consistent corotational force
// is the exact gradient of the elastic energy E(u) and is invariant under
// rigid motions (materials/corotation.hpp), so M a + f(u) = 0 conserves
// H = 1/2 v.M v + E(u), the linear momentum p = sum M v and the angular
// momentum L = sum M x x v. What the integrators do with it:
//  - p is a linear invariant (sum f = 0 at every state and sum K = 0 for
//    every tangent): BDF (IDA) and DIRK (ARKODE) keep it to round-off;
//  - H and L are not kept by BDF2 or an L-stable ESDIRK (both damp), so
//    they drift with the local error control: the drift falls with rtol.
// The paper force (f = R K0 u, not a gradient for p = 2) has no energy to
// conserve and gains energy, exponentially, from an inverted start.
// Stiffness damping with the corotated J^T K0 J is torque-free and zero on
// rigid velocities: it damps vibration and keeps L, and a damped tumbling
// bar ends spinning about its axis of largest inertia (least energy for
// its L).
//
// Cost: IDA and ARKODE resolve every mode the start excites to rtol, so the
// step is set by the top of the mesh's spectrum, not by the motion one
// looks at. An inverted start (all of the strain energy released at once)
// needs about 5e5 IDA steps per second of an E = 1e5 bar; that run uses
// E = 1e3, which is the same motion 10 times slower (t scales as
// sqrt(rho / E) when no other force sets a time), so 2 s of it is the first
// 0.2 s of the stiffer bar.
#include "model_fixtures.hpp"
#include <bbfem/integrators/make_integrator.hpp>
#include <bbfem/util/timer.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

namespace bbfem {
namespace {

/// A 0.4 x 0.1 x 0.1 P2 bar, 4 x 1 x 1 cells, nu = 0.3, rho = 1000 (mass
/// 4 kg; for E = 1e5 the lowest free-free bending mode is near 40 rad/s),
/// free in space.
struct FreeBar {
  Model model;
  Vec3 centroid = Vec3(0.2, 0.05, 0.05);
  double mass = 1000 * 0.4 * 0.1 * 0.1;
  double largest_inertia = mass * (0.4 * 0.4 + 0.1 * 0.1) / 12;  // about y or z through the centroid
  explicit FreeBar(double young) {
    MaterialSpec mat;
    mat.model = MaterialSpec::Model::corotational;
    mat.young = young;
    mat.poisson = 0.3;
    mat.density = 1000;
    model = make_model(box_mesh(Vec3(0.4, 0.1, 0.1), {4, 1, 1}), 2, mat, {});
  }
  /// The free-DOF vector of g(X) at every control point: exact for fields
  /// linear in X (the BB control values of a linear field are its values at
  /// the control points), which all rigid motions and scalings are.
  Eigen::VectorXd field(const std::function<Vec3(const Vec3&)>& g) const {
    Eigen::VectorXd full(3 * model.space.num_control_points());
    for (int k = 0; k < model.space.num_control_points(); ++k)
      full.segment<3>(3 * k) = g(model.space.rest_positions[k]);
    return restrict_to_free(model, full);
  }
};

struct Material {
  CorotationForce force;
  MechanicalOptions options;
};

Material corotational(CorotationForce force, double damping_stiffness = 0) {
  Material m{force, {}};
  MechanicalOptions& o = m.options;
  o.tangent = CorotationTangent::exact;
  o.damping_stiffness = damping_stiffness;
  return m;
}

enum class Method { ida, arkode };
constexpr Method kIda = Method::ida, kArkode = Method::arkode;

IntegratorOptions integrator(Method method, double rtol) {
  const double atol = 1e-3 * rtol;  // 1e-9 at rtol 1e-6
  if (method == kIda) {
    IdaOptions o;
    o.rtol = rtol;
    o.atol = atol;
    return o;
  }
  ArkodeOptions o;
  o.rtol = rtol;
  o.atol = atol;
  return o;
}

std::string name(Method m, double rtol) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%s rtol %.0e", m == kIda ? "IDA" : "ARKODE", rtol);
  return buffer;
}

/// What a run did to the invariants, sampled every 0.01 s.
struct Drift {
  double energy = 0;      // max_t |H(t) - H(0)| / H(0)
  double energy_end = 0;  // (H(T) - H(0)) / H(0)
  double linear = 0;      // max_t |p(t) - p(0)| / max_t sqrt(2 m T_kin(t))
  double angular = 0;     // max_t |L(t) - L(0)| / |L(0)| (absolute when L(0) = 0)
  double energy_start = 0, kinetic_end = 0, elastic_end = 0, angular_start = 0;
  IntegratorSummary status;
  long singular_rotations = 0;
  double seconds = 0;
};

Drift run(const FreeBar& bar, const Material& material, const IntegratorOptions& spec,
          const Eigen::VectorXd& u0, const Eigen::VectorXd& v0, double end) {
  Timer timer;
  MechanicalSystem system(testing::with_material(bar.model, MaterialSpec::Model::corotational, material.force),
                          material.options, Eigen::VectorXd::Zero(bar.model.num_free()));
  auto stepper = make_integrator(spec, system);
  const auto energy = [&](const Eigen::VectorXd& u, const Eigen::VectorXd& v) {
    return system.kinetic_energy(v) + system.elastic_energy(u);
  };
  const MechanicalSystem::Momentum m0 = system.momentum(u0, v0);
  Drift d;
  d.energy_start = energy(u0, v0);
  d.angular_start = m0.angular.norm();
  const double angular_scale = d.angular_start > 0 ? d.angular_start : 1.0;
  double momentum_scale = std::sqrt(2 * bar.mass * system.kinetic_energy(v0)), worst_linear = 0;
  State state{0.0, u0, v0};
  const Eigen::VectorXd &u = state.u, &v = state.v;
  const int samples = static_cast<int>(std::round(end / 0.01));
  for (int i = 1; i <= samples; ++i) {
    stepper->step_to(state, end * i / samples);
    const MechanicalSystem::Momentum m = system.momentum(u, v);
    const double H = energy(u, v);
    d.energy = std::max(d.energy, std::abs(H - d.energy_start) / d.energy_start);
    d.energy_end = (H - d.energy_start) / d.energy_start;
    worst_linear = std::max(worst_linear, (m.linear - m0.linear).norm());
    momentum_scale = std::max(momentum_scale, std::sqrt(2 * bar.mass * system.kinetic_energy(v)));
    d.angular = std::max(d.angular, (m.angular - m0.angular).norm() / angular_scale);
  }
  d.linear = worst_linear / momentum_scale;
  d.kinetic_end = system.kinetic_energy(v);
  d.elastic_end = system.elastic_energy(u);
  d.status = stepper->summary();
  d.singular_rotations = system.counters().singular_rotations;
  d.seconds = timer.seconds();
  return d;
}

void print(const std::string& label, const Drift& d) {
  std::printf("%-42s H0 %8.4g J: energy drift max %.2e (end %+.2e), p %.1e, L %.2e; %ld steps, %ld Newton "
              "iterations, %ld Jacobians, %ld convergence failures, %ld singular rotations; %.1f s\n",
              label.c_str(), d.energy_start, d.energy, d.energy_end, d.linear, d.angular, d.status.steps,
              d.status.newton_iterations, d.status.jacobian_evaluations, d.status.convergence_failures, d.singular_rotations,
              d.seconds);
}

/// Inverted start: positions scaled by (1, 1, -0.6) about the centroid
/// (every element inside out; -0.6 rather than -1, since at an exact mirror
/// image the rotation is not differentiable), drifting and slowly turning
/// so that both momenta are non-zero.
struct InvertedStart {
  Eigen::VectorXd u0, v0;
  explicit InvertedStart(const FreeBar& bar) {
    const Vec3 c = bar.centroid;
    u0 = bar.field([&](const Vec3& X) -> Vec3 { return Vec3(0, 0, -1.6 * (X.z() - c.z())); });
    v0 = bar.field([&](const Vec3& X) -> Vec3 { return Vec3(0.05, -0.03, 0.02) + Vec3(0.5, -0.3, 1.0).cross(X - c); });
  }
};

/// A bend with little high-frequency content: the response of the rest
/// stiffness (shifted by M, K being singular for a free body) to the load
/// M g, g = (0, 0, s^2) with s = 2 (x - c_x) / L, rigid parts taken out
/// M-orthogonally, scaled to a largest displacement `size`. Its modal
/// amplitudes fall as 1 / omega^2; an arbitrary quadratic field of the same
/// size excites the top of the spectrum and costs IDA ~5 times the steps.
Eigen::VectorXd smooth_bend(const FreeBar& bar, double size) {
  MechanicalSystem system(testing::with_material(bar.model, MaterialSpec::Model::linear), MechanicalOptions{},
                          Eigen::VectorXd::Zero(bar.model.num_free()));
  Eigen::MatrixXd rigid(system.size(), 6), M_rigid(system.size(), 6);
  for (int a = 0; a < 3; ++a) {
    rigid.col(a) = bar.field([&](const Vec3&) -> Vec3 { return Vec3::Unit(a); });
    rigid.col(3 + a) = bar.field([&](const Vec3& X) -> Vec3 { return Vec3::Unit(a).cross(X - bar.centroid); });
  }
  for (int a = 0; a < 6; ++a) {
    Eigen::VectorXd column;
    system.mass().multiply(rigid.col(a), column);
    M_rigid.col(a) = column;
  }
  const Eigen::LDLT<Eigen::MatrixXd> gram(rigid.transpose() * M_rigid);
  const auto remove_rigid = [&](Eigen::VectorXd& x) { x -= rigid * gram.solve(M_rigid.transpose() * x); };
  Eigen::VectorXd g = bar.field([&](const Vec3& X) -> Vec3 {
    const double s = (X.x() - bar.centroid.x()) / 0.2;
    return Vec3(0, 0, s * s);
  });
  remove_rigid(g);
  Eigen::VectorXd f, u;
  CscMatrix K, A;
  system.internal_force_and_tangent(Eigen::VectorXd::Zero(system.size()), f, K);
  system.effective_matrix(1.0, 0, 1.0, K, A);  // K + M: a shift of 1 against omega_1^2 ~ 1600
  system.mass().multiply(g, u);
  auto klu = make_klu_solver();
  klu->analyze(A);
  klu->factor(A);
  klu->solve(u);
  remove_rigid(u);
  return size / u.cwiseAbs().maxCoeff() * u;
}

/// Spinning start: omega = 2 pi rad/s about (1, 2, 3) / sqrt(14), off every
/// principal axis (so the bar tumbles), and a smooth bend of 2 mm so that
/// it vibrates besides the vibration of its sudden centrifugal load.
struct SpinningStart {
  Eigen::VectorXd u0, v0;
  explicit SpinningStart(const FreeBar& bar) {
    const Vec3 c = bar.centroid, omega = 2 * M_PI * Vec3(1, 2, 3).normalized();
    u0 = smooth_bend(bar, 0.002);
    v0 = bar.field([&](const Vec3& X) -> Vec3 { return omega.cross(X - c); });
  }
};

// Measured (relative drifts, max over 2 s; p against max sqrt(2 m T_kin)):
//   inverted (E = 1e3), IDA    rtol 1e-6: H 4.5e-6, p 3e-15, L 7.8e-6 (8.9e4 steps)
//                       ARKODE rtol 1e-6: H 1.7e-7, p 9e-16, L 1.2e-7 (5.6e3 steps)
//   spinning (E = 1e5), IDA    rtol 1e-6: H 1.6e-7, p 2e-15, L 5.7e-8 (9.2e4 steps)
//                       ARKODE rtol 1e-6: H 2.4e-9, p 1e-15, L 1.2e-10 (6.5e3 steps)
TEST(Conservation, InvertedStartKeepsEnergyAndMomentaWithIdaAndArkode) {
  const FreeBar bar(1e3);
  const InvertedStart start(bar);
  for (auto method : {kIda, kArkode}) {
    const Drift d = run(bar, corotational(CorotationForce::consistent), integrator(method, 1e-6), start.u0,
                        start.v0, 2.0);
    print("inverted, " + name(method, 1e-6), d);
    EXPECT_LT(d.energy, 1e-4);  // 100 rtol
    EXPECT_LT(d.linear, 1e-12);
    EXPECT_LT(d.angular, 1e-4);
    EXPECT_EQ(d.singular_rotations, 0);  // the start is away from the non-differentiable mirror
  }
}

TEST(Conservation, SpinningStartKeepsEnergyAndMomentaWithIdaAndArkode) {
  const FreeBar bar(1e5);
  const SpinningStart start(bar);
  for (auto method : {kIda, kArkode}) {
    const Drift d = run(bar, corotational(CorotationForce::consistent), integrator(method, 1e-6), start.u0,
                        start.v0, 2.0);
    print("spinning, " + name(method, 1e-6), d);
    EXPECT_LT(d.energy, 1e-4);  // 100 rtol
    EXPECT_LT(d.linear, 1e-12);
    EXPECT_LT(d.angular, 1e-4);
  }
}

// Over 0.5 s of the spinning run, rtol 1e-6 -> 1e-8 (atol 1e-3 rtol):
//   IDA    H 9.5e-8 -> 4.6e-9, L 4.3e-8 -> 2.3e-9: a factor 21, the 100^(2/3)
//          of a second-order method whose step follows rtol^(1/3);
//   ARKODE H 1.1e-9 -> 1.4e-11, L 1.1e-10 -> 2.1e-12: a factor 55-75.
TEST(Conservation, DriftFallsWithTheTolerance) {
  const FreeBar bar(1e5);
  const SpinningStart start(bar);
  for (auto method : {kIda, kArkode}) {
    Drift d[2];
    for (int i = 0; i < 2; ++i) {
      const double rtol = i == 0 ? 1e-6 : 1e-8;
      d[i] = run(bar, corotational(CorotationForce::consistent), integrator(method, rtol), start.u0, start.v0, 0.5);
      print("spinning 0.5 s, " + name(method, rtol), d[i]);
    }
    EXPECT_LT(d[1].energy, 0.1 * d[0].energy);
    EXPECT_LT(d[1].angular, 0.1 * d[0].angular);
  }
}

// Measured: H(0.5 s) = 52 H(0) with both integrators (the same motion: the
// energy comes from the force, not the integrator); |L - L(0)| = 23 |L(0)|.
TEST(Conservation, PaperForceGainsEnergyFromTheInvertedStart) {
  const FreeBar bar(1e3);
  const InvertedStart start(bar);
  for (auto method : {kIda, kArkode}) {
    const Drift d = run(bar, corotational(CorotationForce::paper), integrator(method, 1e-6), start.u0, start.v0, 0.5);
    print("paper force, inverted, " + name(method, 1e-6), d);
    EXPECT_GT(d.energy_end, 10.0);  // H(0.5 s) > 11 H(0); the consistent force keeps it to 1e-5
    EXPECT_GT(d.angular, 1.0);      // and its element torques do not cancel: L is not kept either
    EXPECT_LT(d.linear, 1e-12);     // while its element forces still sum to zero
  }
}

// beta = 0.01 (damping ratio beta omega / 2 = 0.2 for the lowest bending
// mode). Measured at 1 s, spinning: L drift 4e-6 (IDA) and 4e-11 (ARKODE),
// kinetic energy 1.0372 J against L^2 / (2 I_max) = 1.0398 J, elastic
// 0.0054 J; vibrating: H(1 s) / H(0) = 4.8e-6. ARKODE's nonlinear solves
// fail often with this damping (spinning: 2198 convergence failures and
// 4033 Jacobians in 3790 steps; vibrating: 323 failures in 736 steps; IDA:
// 13 and 0 failures):
// 15 s against IDA's 1 s. Both Newton matrices leave out dD(u)/du v.
TEST(Conservation, StiffnessDampingKeepsSpinAndAngularMomentumAndDampsVibration) {
  const FreeBar bar(1e5);
  const SpinningStart spin(bar);
  const Material damped = corotational(CorotationForce::consistent, 0.01);
  for (auto method : {kIda, kArkode}) {
    const Drift s = run(bar, damped, integrator(method, 1e-6), spin.u0, spin.v0, 1.0);
    print("damped spinning, " + name(method, 1e-6), s);
    // The tumbling bar settles into a spin about a major axis: kinetic
    // energy L^2 / (2 I_max) (a little less: the centrifugal stretch raises
    // I), and a steady centrifugal strain energy.
    const double major_axis_spin = s.angular_start * s.angular_start / (2 * bar.largest_inertia);
    std::printf("  at 1 s: kinetic %.5g J (L^2 / 2 I_max = %.5g J), elastic %.3g J\n", s.kinetic_end,
                major_axis_spin, s.elastic_end);
    EXPECT_LT(s.angular, 1e-4);
    EXPECT_NEAR(s.kinetic_end, major_axis_spin, 0.01 * major_axis_spin);
    EXPECT_LT(s.elastic_end, 0.01 * s.kinetic_end);

    const Drift w = run(bar, damped, integrator(method, 1e-6), smooth_bend(bar, 0.01),
                        Eigen::VectorXd::Zero(bar.model.num_free()), 1.0);
    print("damped vibrating, " + name(method, 1e-6), w);
    std::printf("  H(1 s) / H(0) = %.2e\n", 1 + w.energy_end);
    EXPECT_LT(1 + w.energy_end, 1e-4);
  }
}

}  // namespace
}  // namespace bbfem
