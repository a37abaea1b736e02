// Loads and motion in time (time_function.hpp, prescribed_motion.hpp, the
// time-aware MechanicalSystem) through every integrator: time functions and
// their validation; the prescribed kinematics against finite differences; a
// force pulse on a free body, whose momentum must equal the impulse (the
// internal forces sum to zero, so p' = F(t) exactly); a slowly ramped load
// against the static answer; a clamp translating a body at its own velocity
// (the exact solution is the rigid translation); a clamp rotating from t = 0
// at a nonzero rate, where IDA and ARKODE need consistent initial
// conditions; the static solve of a moving clamp.
#include <bbfem/fem/boundary.hpp>
#include <bbfem/fem/prescribed_motion.hpp>
#include <bbfem/fem/static_solver.hpp>
#include <bbfem/fem/time_function.hpp>
#include <bbfem/integrators/make_integrator.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/util/error.hpp>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace bbfem {
namespace {

TEST(TimeFunction, PiecewiseLinearAndConstantOutside) {
  const TimeFunction f({{0.0, 0.0}, {1.0, 2.0}, {3.0, 2.0}, {4.0, -1.0}});
  EXPECT_DOUBLE_EQ(f.value(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(f.value(0.5), 1.0);
  EXPECT_DOUBLE_EQ(f.value(2.0), 2.0);
  EXPECT_DOUBLE_EQ(f.value(3.5), 0.5);
  EXPECT_DOUBLE_EQ(f.value(10.0), -1.0);
  EXPECT_DOUBLE_EQ(f.slope(0.5), 2.0);
  EXPECT_DOUBLE_EQ(f.slope(-0.5), 0.0);
  EXPECT_DOUBLE_EQ(f.slope(5.0), 0.0);
  // At a kink, the segment on the side asked for.
  EXPECT_DOUBLE_EQ(f.slope(1.0, Side::before), 2.0);
  EXPECT_DOUBLE_EQ(f.slope(1.0, Side::after), 0.0);
  EXPECT_DOUBLE_EQ(f.slope(3.0, Side::after), -3.0);
  EXPECT_DOUBLE_EQ(f.slope(4.0, Side::before), -3.0);
  EXPECT_DOUBLE_EQ(f.slope(4.0, Side::after), 0.0);
  EXPECT_DOUBLE_EQ(f.slope(0.0, Side::before), 0.0);
  EXPECT_EQ(f.breakpoints(), (std::vector<double>{0, 1, 3, 4}));
  EXPECT_FALSE(f.is_constant());

  const TimeFunction one;
  EXPECT_DOUBLE_EQ(one.value(7.0), 1.0);
  EXPECT_TRUE(one.is_constant());
  EXPECT_TRUE(one.breakpoints().empty());
  const TimeFunction c = TimeFunction::constant(0.25);
  EXPECT_DOUBLE_EQ(c.value(-3.0), 0.25);
  EXPECT_DOUBLE_EQ(c.slope(0.0), 0.0);
  EXPECT_EQ(merge_breakpoints({{0, 2}, {1, 2}, {}}), (std::vector<double>{0, 1, 2}));
}

TEST(TimeFunction, BadPointsNameTheKeyAndThePoint) {
  const auto message = [](std::vector<std::array<double, 2>> p) {
    try {
      TimeFunction f(std::move(p), "loads[1].scale");
    } catch (const InputError& e) {
      return std::string(e.what()) + " | " + e.key();
    }
    return std::string("no error");
  };
  EXPECT_NE(message({{0.0, 0.0}, {1.0, 1.0}, {1.0, 2.0}}).find("loads[1].scale[2]: the times must increase strictly"),
            std::string::npos);
  EXPECT_NE(message({{0.0, 0.0}, {-1.0, 1.0}}).find("| loads[1].scale[1]"), std::string::npos);
  EXPECT_NE(message({{0.0, NAN}}).find("loads[1].scale[0]: expected finite numbers"), std::string::npos);
  EXPECT_NE(message({}).find("loads[1].scale: expected at least one point"), std::string::npos);
}

/// Box [0,1] x [0,0.2] x [0,0.2], P2, clamped at x = 0 (with `motion` when given).
Model bar(MaterialSpec::Model kind, const std::optional<MotionSpec>& motion, std::array<int, 3> cells = {4, 1, 1},
          double young = 1e6) {
  MaterialSpec mat;
  mat.model = kind;
  mat.young = young;
  mat.density = 1000;
  FixedSpec wall;
  wall.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
  wall.motion = motion;
  return make_model(box_mesh(Vec3(1, 0.2, 0.2), cells), 2, mat, {wall});
}

TEST(PrescribedMotion, VelocityAndAccelerationAreDerivativesOfTheMap) {
  MotionSpec m;
  m.translation = translation_path({{0, 0, 0, 0}, {2, 0.2, -0.1, 0.4}}, "translation");
  m.axis = Vec3(1, 1, 0);
  m.center = Vec3(0, 0.1, 0.1);
  m.angle = TimeFunction({{0.0, 0.0}, {2.0, 3.0}});
  const Model model = bar(MaterialSpec::Model::linear, m);
  ASSERT_FALSE(model.motion.empty());
  const auto& rest = model.space.rest_positions;
  const int full = 3 * model.space.num_control_points();
  const auto at = [&](double t, Eigen::VectorXd* u, Eigen::VectorXd* v, Eigen::VectorXd* a) {
    if (u) u->setZero(full);
    if (v) v->setZero(full);
    if (a) a->setZero(full);
    model.motion.evaluate(t, Side::after, rest, u, v, a);
  };
  Eigen::VectorXd u, v, a, up, um, vp, vm;
  const double t = 0.7, h = 1e-5;
  at(t, &u, &v, &a);
  at(t + h, &up, &vp, nullptr);
  at(t - h, &um, &vm, nullptr);
  EXPECT_LT((v - (up - um) / (2 * h)).norm(), 1e-7 * v.norm());
  EXPECT_LT((a - (vp - vm) / (2 * h)).norm(), 1e-6 * a.norm());
  // A moved control point keeps its distance to the centre up to T: a rigid map.
  for (int n : model.motion.regions()[0].nodes) {
    const Vec3 x = rest[n] + u.segment<3>(3 * n) - Vec3(0.2 * t / 2, -0.1 * t / 2, 0.4 * t / 2);
    EXPECT_NEAR((x - m.center).norm(), (rest[n] - m.center).norm(), 1e-12);
  }
  EXPECT_EQ(model.motion.breakpoints(), (std::vector<double>{0, 2}));
}

TEST(PrescribedMotion, NeedsAllThreeComponentsClamped) {
  MaterialSpec mat;
  FixedSpec wall;
  wall.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
  wall.components = {true, true, false};
  wall.motion = MotionSpec{};
  try {
    make_model(box_mesh(Vec3(1, 0.2, 0.2), {2, 1, 1}), 2, mat, {wall}, "scene.json");
    FAIL() << "a motion on a partial clamp was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scene.json: fixed[0].motion: a prescribed motion needs all three"),
              std::string::npos)
        << e.what();
  }
}

struct Method {
  std::string name;
  IntegratorOptions options;
};

/// Every integrator at a setting accurate for the scenes below (fixed steps of dt).
std::vector<Method> every_method(double dt, double rtol, double atol) {
  ImplicitEulerOptions linearized;
  linearized.dt = dt;
  ImplicitEulerOptions full = linearized;
  full.full_newton = true;
  full.tol = 1e-10;
  GeneralizedAlphaOptions alpha;
  alpha.dt = dt;
  alpha.tol = 1e-10;
  IdaOptions ida;
  ida.rtol = rtol;
  ida.atol = atol;
  ArkodeOptions arkode;
  arkode.rtol = rtol;
  arkode.atol = atol;
  return {{"implicit-euler linearized", linearized},
          {"implicit-euler full", full},
          {"generalized-alpha", alpha},
          {"ida", ida},
          {"arkode", arkode}};
}

TEST(TimeLoads, ExternalForceIsTheSumOfScaledLoads) {
  auto model = std::make_shared<const Model>(bar(MaterialSpec::Model::linear, std::nullopt));
  const Eigen::VectorXd g = restrict_to_free(*model, gravity_load(*model, Vec3(0, 0, -9.81)));
  const Eigen::VectorXd h = Eigen::VectorXd::Ones(model->num_free());
  MechanicalSystem system(model, MechanicalOptions{},
                          std::vector<TimedLoad>{{g, TimeFunction({{0.0, 0.0}, {1.0, 1.0}})}, {h, TimeFunction::constant(2.0)}});
  EXPECT_EQ(system.external_force(), 2.0 * h);  // at t = 0 the ramp is 0
  system.set_time(0.25);
  EXPECT_LT((system.external_force() - (0.25 * g + 2.0 * h)).norm(), 1e-14 * g.norm());
  EXPECT_EQ(system.breakpoints(), (std::vector<double>{0, 1}));
  EXPECT_TRUE(system.time_dependent());
  EXPECT_FALSE(system.has_motion());
}

// A free body (no clamp) pushed by a trapezoidal force pulse, ramped up,
// held, released: the internal forces of a translation-invariant material sum
// to zero, so the momentum obeys p' = F(t) exactly and must end at the impulse
// F_0 int s dt = F_0 * 0.3 for every integrator: for the fixed-step schemes
// because the rule at the step's end (or at t_{n+1-alpha_f}) errs by opposite
// amounts on the two ramps of a symmetric pulse whose kinks lie on the step
// grid; for IDA and ARKODE (adaptive) to their tolerance, which holds only
// because they stop at the kinks instead of stepping across them.
TEST(TimeLoads, ForcePulseOnAFreeBodyGivesMomentumEqualToTheImpulse) {
  MaterialSpec mat;
  mat.model = MaterialSpec::Model::corotational;
  mat.young = 1e5;
  auto model = std::make_shared<const Model>(make_model(box_mesh(Vec3(1, 0.2, 0.2), {2, 1, 1}), 2, mat, {}));
  // A face load at x = 1 (it also bends and spins the body: the internal
  // dynamics must not change the momentum).
  LoadSpec end;
  end.box = {Vec3(1 - 1e-9, -1, -1), Vec3(1 + 1e-9, 1, 1)};
  end.total_force = Vec3(3.0, 0.0, -2.0);
  const Eigen::VectorXd F =
      restrict_to_free(*model, traction_load(*model, boundary_faces(model->mesh), end, 0));
  const TimeFunction pulse({{0.1, 0.0}, {0.2, 1.0}, {0.3, 1.0}, {0.4, 0.0}});
  const Vec3 impulse = 0.2 * end.total_force;  // int s dt = 0.05 + 0.1 + 0.05
  for (const Method& m : every_method(0.01, 1e-8, 1e-10)) {
    SCOPED_TRACE(m.name);
    MechanicalSystem system(model, MechanicalOptions{}, std::vector<TimedLoad>{{F, pulse}});
    auto integrator = make_integrator(m.options, system);
    State s{0.0, Eigen::VectorXd::Zero(system.size()), Eigen::VectorXd::Zero(system.size())};
    for (double t : {0.15, 0.25, 0.35, 0.5, 1.0}) integrator->step_to(s, t);
    const Vec3 p = system.momentum(s.u, s.v).linear;
    // The fixed-step schemes to their Newton tolerance; IDA and ARKODE to
    // 100 rtol: their Newton iterations stop at a fraction of the local
    // error weights, and that residual (which need not sum to zero) adds up
    // over the ~10^3 steps.
    const bool adaptive = m.name == "ida" || m.name == "arkode";
    EXPECT_LT((p - impulse).norm(), (adaptive ? 1e-6 : 1e-12) * impulse.norm()) << "p = " << p.transpose();
    std::printf("%s: |p - impulse| / |impulse| = %.2e\n", m.name.c_str(), (p - impulse).norm() / impulse.norm());
  }
}

// A cantilever (linear material, clamped at x = 0) under a tip load ramped
// from 0 to 1 over 0.5 s, then held, with mass damping (the lowest mode, 5 Hz,
// at 31% of critical): at t = 0.9 s it must rest at the static deflection
// K u = F. The ramp leaves a transient of about u_s / (omega T) = 6% that
// decays as exp(-alpha t / 2) = exp(-4) over the hold: 0.1% of u_s at most,
// so 0.5% is the bound.
TEST(TimeLoads, SlowLoadRampEndsAtTheStaticAnswer) {
  auto model = std::make_shared<const Model>(bar(MaterialSpec::Model::linear, std::nullopt, {6, 1, 1}, 1e8));
  LoadSpec tip;
  tip.box = {Vec3(1 - 1e-9, -1, -1), Vec3(1 + 1e-9, 1, 1)};
  tip.total_force = Vec3(0, 0, -2000);
  const Eigen::VectorXd F = restrict_to_free(*model, traction_load(*model, boundary_faces(model->mesh), tip, 0));
  MechanicalOptions damped;
  damped.damping_mass = 20;
  MechanicalSystem statics(model, damped, F);
  const Eigen::VectorXd u_static = solve_static(statics, *make_klu_solver()).u;
  for (const Method& m : every_method(0.005, 1e-6, 1e-8)) {
    SCOPED_TRACE(m.name);
    MechanicalSystem system(model, damped, std::vector<TimedLoad>{{F, TimeFunction({{0.0, 0.0}, {0.5, 1.0}})}});
    auto integrator = make_integrator(m.options, system);
    State s{0.0, Eigen::VectorXd::Zero(system.size()), Eigen::VectorXd::Zero(system.size())};
    integrator->step_to(s, 0.5);
    integrator->step_to(s, 0.9);
    EXPECT_LT((s.u - u_static).norm(), 5e-3 * u_static.norm());
    std::printf("%s: |u - u_static| / |u_static| = %.2e\n", m.name.c_str(), (s.u - u_static).norm() / u_static.norm());
  }
}

// A clamp that translates at the velocity V the whole body starts with: the
// exact solution is the rigid translation u = V t (stiffness damping, which
// does not damp it, couples the clamp's velocity through D_fp v_p). Every
// integrator must reproduce it to round-off: every force it evaluates is
// zero on that path, the coupling terms included.
TEST(Motion, ClampMovingWithTheBodyTranslatesItRigidly) {
  const Vec3 V(0.02, -0.01, 0.03);
  MotionSpec m;
  m.translation = translation_path({{0, 0, 0, 0}, {1, V.x(), V.y(), V.z()}}, "translation");
  for (auto kind : {MaterialSpec::Model::linear, MaterialSpec::Model::corotational}) {
    auto model = std::make_shared<const Model>(bar(kind, m));
    MechanicalOptions damped;
    damped.damping_stiffness = 0.01;
    for (const Method& method : every_method(0.01, 1e-7, 1e-10)) {
      SCOPED_TRACE(method.name + (kind == MaterialSpec::Model::linear ? " linear" : " corotational"));
      MechanicalSystem system(model, damped, Eigen::VectorXd::Zero(model->num_free()));
      auto integrator = make_integrator(method.options, system);
      Eigen::VectorXd v0(system.size());
      for (int i = 0; i < system.size(); ++i) v0[i] = V[i % 3];  // free DOFs come in (x, y, z) per node here
      State s{0.0, Eigen::VectorXd::Zero(system.size()), v0};
      integrator->step_to(s, 0.5);
      // To round-off where every solve is exact: a linear material, or a
      // Newton converged tightly; IDA and ARKODE stop their Newton at a
      // fraction of rtol; the linearized Euler step stops after one
      // iteration, whose error (the corotational force's curvature, the
      // clamp a step ahead) is first order in dt.
      const bool linearized = method.name == "implicit-euler linearized";
      const bool adaptive = method.name == "ida" || method.name == "arkode";
      const double bound = kind == MaterialSpec::Model::linear ? 1e-9 : linearized ? 1e-3 : adaptive ? 1e-6 : 1e-9;
      Eigen::VectorXd u_exact = 0.5 * v0;
      EXPECT_LT((s.u - u_exact).norm(), bound * u_exact.norm());
      EXPECT_LT((s.v - v0).norm(), 10 * bound * v0.norm());
      // The full vectors carry the clamp's motion.
      const Eigen::VectorXd full = system.full_displacement(0.5, s.u);
      for (int n : model->motion.regions()[0].nodes) EXPECT_LT((full.segment<3>(3 * n) - 0.5 * V).norm(), 1e-15);
      EXPECT_LT((system.full_velocity(0.5, s.v).segment<3>(0) - V).norm(), 1e-9);
    }
  }
}

// A clamp that rotates from t = 0 at 2 rad/s about the bar's axis, the bar at
// rest: its neighbours get their consistent initial acceleration from the
// coupling (IDA's y'(0), ARKODE's first stage), the rotation ramps to 0.4 rad
// and holds (a kink at t = 0.2). IDA and ARKODE must finish and agree with
// each other and with the fixed-step schemes at a small step.
TEST(Motion, RotatingClampFromTheStartIsConsistentInEveryIntegrator) {
  MotionSpec m;
  m.axis = Vec3(1, 0, 0);
  m.center = Vec3(0, 0.1, 0.1);
  m.angle = TimeFunction({{0.0, 0.0}, {0.2, 0.4}});
  auto model = std::make_shared<const Model>(bar(MaterialSpec::Model::corotational, m, {4, 1, 1}, 1e6));
  MechanicalOptions damped;
  damped.damping_stiffness = 1e-3;
  std::vector<Eigen::VectorXd> ends;
  std::vector<Method> methods = every_method(1e-3, 1e-6, 1e-9);
  for (const Method& method : methods) {
    SCOPED_TRACE(method.name);
    MechanicalSystem system(model, damped, Eigen::VectorXd::Zero(model->num_free()));
    auto integrator = make_integrator(method.options, system);
    State s{0.0, Eigen::VectorXd::Zero(system.size()), Eigen::VectorXd::Zero(system.size())};
    ASSERT_NO_THROW(integrator->step_to(s, 0.1));
    ASSERT_NO_THROW(integrator->step_to(s, 0.3));
    ends.push_back(system.full_displacement(0.3, s.u));
  }
  const Eigen::VectorXd& ida = ends[3];
  for (std::size_t k = 0; k < ends.size(); ++k)
    std::printf("%s: |u - u_ida| / |u_ida| = %.2e\n", methods[k].name.c_str(), (ends[k] - ida).norm() / ida.norm());
  EXPECT_LT((ends[4] - ida).norm(), 1e-4 * ida.norm()) << "arkode";
  // Implicit Euler's first-order error at dt = 1e-3 is 2e-3 here (its
  // numerical damping of the impulsive start), generalized-alpha's 5e-5.
  for (int k = 0; k < 3; ++k) EXPECT_LT((ends[k] - ida).norm(), 1e-2 * ida.norm()) << methods[k].name;
}

// The static solve of a clamp moved to its place at the system's time: for a
// linear material that is K_ff u_f = -K_fp u_p. A translated and rotated
// clamp at the end of a cantilever whose other end is fixed: the solution
// does not depend on the path, only on the final place, and the corotational
// material (load steps) agrees with the linear one for a small motion.
TEST(Motion, StaticSolveUsesTheMotionAtTheSystemsTime) {
  MaterialSpec mat;
  mat.young = 1e6;
  FixedSpec wall, plate;
  wall.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
  plate.box = {Vec3(1 - 1e-9, -1, -1), Vec3(1 + 1e-9, 1, 1)};
  MotionSpec m;
  m.translation = translation_path({{0, 0, 0, 0}, {1, -1e-3, 0, 2e-3}, {2, 0, 0, 0}}, "translation");
  plate.motion = m;
  std::vector<Eigen::VectorXd> answers;
  for (auto kind : {MaterialSpec::Model::linear, MaterialSpec::Model::corotational}) {
    mat.model = kind;
    auto model = std::make_shared<const Model>(make_model(box_mesh(Vec3(1, 0.2, 0.2), {4, 1, 1}), 2, mat, {wall, plate}));
    MechanicalSystem system(model, MechanicalOptions{}, Eigen::VectorXd::Zero(model->num_free()));
    system.set_time(1.0);
    StaticOptions options;
    options.load_steps = 2;
    const StaticResult r = solve_static(system, *make_klu_solver(), options);
    EXPECT_LT(r.residual_norm, 1e-8);
    const Eigen::VectorXd u = system.full_displacement(1.0, r.u);
    // The plate's control points are where the motion puts them.
    for (int n : model->motion.regions()[0].nodes) EXPECT_LT((u.segment<3>(3 * n) - Vec3(-1e-3, 0, 2e-3)).norm(), 1e-15);
    answers.push_back(u);
    if (kind == MaterialSpec::Model::linear) {
      // K_ff u_f + K_fp u_p = 0 in the free rows: checked through the
      // assembled stiffness of the whole body with the plate free.
      Model open = make_model(box_mesh(Vec3(1, 0.2, 0.2), {4, 1, 1}), 2, mat, {wall});
      CscMatrix K;
      assemble_stiffness(open, K);
      Eigen::VectorXd Ku;
      K.multiply(restrict_to_free(open, u), Ku);
      // Rows of the control points that are free in the clamped model.
      const Eigen::VectorXd r_full = expand_from_free(open, Ku);
      double worst = 0;
      for (int i = 0; i < static_cast<int>(r_full.size()); ++i)
        if (model->dofs.free_index[i] >= 0) worst = std::max(worst, std::abs(r_full[i]));
      EXPECT_LT(worst, 1e-9 * mat.young * 1e-3);
    }
  }
  EXPECT_LT((answers[1] - answers[0]).norm(), 1e-2 * answers[0].norm());
}

}  // namespace
}  // namespace bbfem
