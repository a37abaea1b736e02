// The one time-integrator interface (time_integrator.hpp): every method
// treats the state it is given the same way, continues from the state it
// returned, restarts from any other, and integrate() calls the observer at
// every output time.
#include "model_fixtures.hpp"
#include <bbfem/integrators/make_integrator.hpp>

#include <gtest/gtest.h>

#include <type_traits>

namespace bbfem {
namespace {

// A system a temporary cannot be bound to: the integrators keep a reference.
static_assert(!std::is_constructible_v<ImplicitEuler, MechanicalSystem&&, const ImplicitEulerOptions&>);
static_assert(!std::is_constructible_v<IdaIntegrator, MechanicalSystem&&, const IdaOptions&>);
static_assert(!std::is_constructible_v<ArkodeIntegrator, MechanicalSystem&&, const ArkodeOptions&>);
static_assert(std::is_constructible_v<ImplicitEuler, MechanicalSystem&, const ImplicitEulerOptions&>);

/// A corotational P2 cantilever 1 x 0.1 x 0.1 (8 x 1 x 1 cells) clamped at
/// x = 0, released from a bent shape (tip 0.05 m down) with an upward
/// velocity, under gravity.
struct Cantilever {
  Model model;
  Eigen::VectorXd gravity, u0, v0;
  int tip = -1;  // free DOF of the tip's z displacement
  Cantilever() {
    MaterialSpec mat;
    mat.model = MaterialSpec::Model::corotational;
    mat.young = 1e6;
    mat.density = 1000;
    FixedSpec wall;
    wall.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
    model = make_model(box_mesh(Vec3(1, 0.1, 0.1), {8, 1, 1}), 2, mat, {wall});
    gravity = restrict_to_free(model, gravity_load(model, Vec3(0, 0, -9.81)));
    Eigen::VectorXd u(3 * model.space.num_control_points()), v(u.size());
    for (int k = 0; k < model.space.num_control_points(); ++k) {
      const Vec3& X = model.space.rest_positions[k];
      u.segment<3>(3 * k) = Vec3(0, 0, -0.05 * X.x() * X.x());
      v.segment<3>(3 * k) = Vec3(0, 0, 0.3 * X.x());
      if ((X - Vec3(1, 0, 0)).norm() < 1e-12) tip = model.dofs(k, 2);
    }
    u0 = restrict_to_free(model, u);
    v0 = restrict_to_free(model, v);
  }
};

std::vector<std::pair<std::string, IntegratorOptions>> accurate_methods() {
  ImplicitEulerOptions euler;
  euler.dt = 2e-6;
  euler.full_newton = true;
  euler.tol = 1e-10;
  IdaOptions ida;
  ida.rtol = 1e-8;
  ida.atol = 1e-11;
  ArkodeOptions arkode;
  arkode.rtol = 1e-8;
  arkode.atol = 1e-11;
  return {{"implicit-euler", euler}, {"ida", ida}, {"arkode", arkode}};
}

// Regression: implicit Euler once took its start from the state passed to
// each call while IDA and ARKODE took theirs at construction, so the same
// caller code gave |u| = 0 with one and the released motion with the others.
TEST(TimeIntegrator, EveryMethodStartsFromTheStateItIsGiven) {
  const Cantilever c;
  ASSERT_GE(c.tip, 0);
  MechanicalSystem system(c.model, MechanicalOptions{}, c.gravity);
  const double t = 2e-3;
  std::vector<double> tips;
  for (const auto& [name, options] : accurate_methods()) {
    auto integrator = make_integrator(options, system);
    EXPECT_EQ(integrator->method(), name);
    State s{0.0, c.u0, c.v0};
    integrator->step_to(s, t);
    EXPECT_DOUBLE_EQ(s.t, t) << name;
    tips.push_back(s.u[c.tip]);
    std::printf("%-15s tip z(%g) = %.9f (z(0) = %.9f)\n", name.c_str(), t, s.u[c.tip], c.u0[c.tip]);
  }
  // The tip moves 4e-3 m in that time (released bend, upward velocity);
  // the three agree far better than that: implicit Euler to its O(h)
  // error, IDA and ARKODE to their tolerance. A method that ignored the
  // start (the old implicit-Euler bug) would sit near 0.
  const double moved = std::abs(tips[1] - c.u0[c.tip]);
  EXPECT_GT(moved, 3e-3);
  EXPECT_NEAR(tips[1], tips[2], 1e-6 * moved);
  EXPECT_NEAR(tips[0], tips[1], 3e-3 * moved);
}

TEST(TimeIntegrator, ContinuesFromItsOwnStateAndRestartsFromAnyOther) {
  const Cantilever c;
  MechanicalSystem system(c.model, MechanicalOptions{}, c.gravity);
  for (const auto& [name, options] : accurate_methods()) {
    auto once = make_integrator(options, system);
    State a{0.0, c.u0, c.v0};
    once->step_to(a, 1e-3);
    auto twice = make_integrator(options, system);
    State b{0.0, c.u0, c.v0};
    twice->step_to(b, 4e-4);
    twice->step_to(b, 1e-3);
    EXPECT_EQ(twice->summary().restarts, 0) << name;
    // Implicit Euler's steps do not depend on the output times: bitwise the
    // same. IDA and ARKODE stop at 4e-4 by interpolation and go on with
    // the same steps: the same to round-off of the interpolant.
    const double scale = (a.u - c.u0).norm();
    if (name == "implicit-euler") EXPECT_EQ((a.u - b.u).norm(), 0.0);
    else EXPECT_LT((a.u - b.u).norm(), 1e-6 * scale) << name;
    // A changed state is a new initial value problem from that state.
    State changed = b;
    changed.v.setZero();
    twice->step_to(changed, 2e-3);
    EXPECT_EQ(twice->summary().restarts, 1) << name;
    auto fresh = make_integrator(options, system);
    State reference = b;
    reference.v.setZero();
    fresh->step_to(reference, 2e-3);
    EXPECT_LT((changed.u - reference.u).norm(), 1e-6 * scale) << name;
  }
}

TEST(TimeIntegrator, IntegrateCallsTheObserverAtEveryOutputTime) {
  EXPECT_EQ(output_times(0, 1, 0.25), (std::vector<double>{0.25, 0.5, 0.75, 1.0}));
  EXPECT_EQ(output_times(0, 1, 0.3), (std::vector<double>{0.3, 0.6, 0.8999999999999999, 1.0}));
  EXPECT_EQ(output_times(0, 0.3, 0.1).size(), 3u);  // 0.3 / 0.1 = 2.9999999999999996: no sliver
  EXPECT_TRUE(output_times(1, 1, 0.1).empty());
  EXPECT_THROW(output_times(0, 1, 0), InputError);

  const Cantilever c;
  MechanicalSystem system(c.model, MechanicalOptions{}, c.gravity);
  ImplicitEulerOptions o;
  o.dt = 1e-4;
  ImplicitEuler euler(system, o);
  State s{0.0, c.u0, c.v0};
  std::vector<double> seen;
  EXPECT_TRUE(integrate(euler, s, output_times(0, 1e-3, 2.5e-4), [&](const State& state, const TimeIntegrator& i) {
    seen.push_back(state.t);
    EXPECT_EQ(&i, &euler);
    return true;
  }));
  // Implicit Euler reaches an output time that is not a multiple of dt with
  // the first step that passes it, and says so in the state's time.
  const std::vector<double> expected = {0, 3e-4, 5e-4, 8e-4, 1e-3};
  ASSERT_EQ(seen.size(), expected.size());
  for (std::size_t k = 0; k < seen.size(); ++k) EXPECT_NEAR(seen[k], expected[k], 1e-15);
  EXPECT_EQ(euler.summary().steps, 10);
  // The observer stops it: no step after the time it said no.
  seen.clear();
  EXPECT_FALSE(integrate(euler, s, output_times(1e-3, 2e-3, 5e-4), [&](const State& state, const TimeIntegrator&) {
    seen.push_back(state.t);
    return state.t < 1.4e-3;
  }));
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_NEAR(seen[1], 1.5e-3, 1e-15);
  EXPECT_EQ(euler.summary().steps, 15);
}

TEST(TimeIntegrator, OptionsAreValidatedBeforeAnyWork) {
  const Cantilever c;
  MechanicalSystem system(c.model, MechanicalOptions{}, c.gravity);
  ImplicitEulerOptions euler;
  euler.dt = 0;
  EXPECT_THROW(make_integrator(euler, system), InputError);
  IdaOptions ida;
  ida.max_order = 7;
  EXPECT_THROW(make_integrator(ida, system), InputError);
  ArkodeOptions arkode;
  arkode.table = "NO_SUCH_TABLE";
  EXPECT_THROW(make_integrator(arkode, system), InputError);
  State wrong{0.0, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)};
  EXPECT_THROW(make_integrator(ImplicitEulerOptions{}, system)->step_to(wrong, 1e-3), InputError);
}

}  // namespace
}  // namespace bbfem
