// The clock every fixed-step scheme shares (integrators/fixed_step.hpp) on a
// toy scheme whose steps are exact (u' = v, v' = 0) and fail on command:
// step cutting down to the floor and back to the nominal step, nominal
// output times, the fallback at the floor, the state after a failure, the
// step budget, and errors that are never retried.
#include <bbfem/integrators/fixed_step.hpp>
#include <bbfem/util/error.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

namespace bbfem {
namespace {

/// u+ = u + h v (exact for v' = 0); attempt_step throws SolverError when
/// fails(t, h) says so, t the start of the (sub-)step.
class ToyScheme final : public FixedStepIntegrator {
 public:
  ToyScheme(double dt, const StepControl& control, std::function<bool(double, double)> fails)
      : FixedStepIntegrator("toy", dt, control), fails_(std::move(fails)) {}
  std::string method() const override { return "toy"; }
  double dissipated() const override { return 0; }
  const LinearSolver* linear_solver() const override { return nullptr; }

  std::function<void(double)> error = [](double) { throw SolverError("no convergence"); };
  bool has_fallback = false;
  std::vector<double> attempted, fallen_back;  // step sizes

 private:
  void attempt_step(Eigen::VectorXd& u, Eigen::VectorXd& v, double h) override {
    attempted.push_back(h);
    u += 0.5 * h * v;  // half done when it fails: the clock must restore u
    if (fails_(step_time(), h)) error(h);
    u += 0.5 * h * v;
  }
  bool fallback_step(Eigen::VectorXd& u, Eigen::VectorXd& v, double h) override {
    if (!has_fallback) return false;
    fallen_back.push_back(h);
    u += h * v;
    return true;
  }
  void method_summary(IntegratorSummary&) const override {}

  std::function<bool(double, double)> fails_;
};

State start() { return State{0.0, Eigen::VectorXd::Constant(2, 1.0), Eigen::VectorXd::Constant(2, 2.0)}; }

TEST(FixedStep, AFailedStepIsCutIntoHalvesAndTheNextStepIsNominal) {
  // Steps that start in [0.3, 0.34) only succeed at h <= dt / 4.
  const double dt = 0.1;
  ToyScheme toy(dt, StepControl{}, [&](double t, double h) { return t > 0.29 && t < 0.34 && h > 0.26 * dt; });
  State s = start();
  toy.step_to(s, 0.6);
  const IntegratorSummary st = toy.summary();
  EXPECT_DOUBLE_EQ(s.t, 0.6);
  EXPECT_NEAR(s.u[0], 1.0 + 2.0 * 0.6, 1e-14);  // cut steps add up to the nominal one
  EXPECT_EQ(st.step_cuts, 2);                    // dt -> 2 x dt/2, the first dt/2 -> 2 x dt/4
  EXPECT_EQ(st.steps, 5 + 3);                    // 5 nominal steps and the one cut into dt/4, dt/4, dt/2
  EXPECT_DOUBLE_EQ(st.last_step, dt);            // back to the nominal step
  EXPECT_EQ(st.fallback_steps, 0);
  // The attempts: 3 nominal, the failed dt, dt/2 (fails), dt/4 twice, dt/2
  // (starts at 0.35: succeeds), then nominal again.
  const std::vector<double> expected = {dt, dt, dt, dt, dt / 2, dt / 4, dt / 4, dt / 2, dt, dt};
  ASSERT_EQ(toy.attempted.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) EXPECT_DOUBLE_EQ(toy.attempted[k], expected[k]) << k;
}

TEST(FixedStep, AtTheFloorTheFallbackTakesTheStepOrTheRunEnds) {
  // Every attempt from t in [0.2, 0.3) fails; max_cuts 2: the floor is dt / 4.
  const double dt = 0.1;
  const auto fails = [](double t, double) { return t > 0.19 && t < 0.29; };
  StepControl control;
  control.max_cuts = 2;
  {
    ToyScheme toy(dt, control, fails);
    toy.has_fallback = true;
    State s = start();
    toy.step_to(s, 0.5);
    const IntegratorSummary st = toy.summary();
    EXPECT_DOUBLE_EQ(s.t, 0.5);
    EXPECT_NEAR(s.u[0], 1.0 + 2.0 * 0.5, 1e-14);
    EXPECT_EQ(st.fallback_steps, 4);  // the four quarters of the step at 0.2
    EXPECT_EQ(st.step_cuts, 3);
    ASSERT_EQ(toy.fallen_back.size(), 4u);
    for (double h : toy.fallen_back) EXPECT_DOUBLE_EQ(h, dt / 4);
  }
  for (bool fallback_off : {false, true}) {
    // No fallback (the scheme has none, or StepControl::fallback is off):
    // the run ends, the state at the start of the sub-step that failed.
    StepControl c = control;
    c.fallback = !fallback_off;
    ToyScheme toy(dt, c, fails);
    toy.has_fallback = fallback_off;  // has one, but switched off
    State s = start();
    try {
      toy.step_to(s, 0.5);
      FAIL() << "expected an IntegrationError";
    } catch (const IntegrationError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("failed at the step floor h = 0.025 (dt / 2^2, max_step_cuts 2): no convergence"),
                std::string::npos)
          << what;
      EXPECT_DOUBLE_EQ(e.t(), 0.2);
      EXPECT_EQ(s.t, e.t());
      EXPECT_NEAR(s.u[0], 1.0 + 2.0 * s.t, 1e-14);  // u at s.t, not half a step on
    }
    EXPECT_TRUE(toy.fallen_back.empty());
  }
}

TEST(FixedStep, OutputTimesStayNominal) {
  // dt does not divide the output interval: outputs land on the first step
  // past each output time, with or without cuts, and the step sequence does
  // not depend on them.
  const double dt = 0.03;
  ToyScheme cut(dt, StepControl{}, [](double t, double h) { return t < 0.1 && h > 0.02; });
  ToyScheme plain(dt, StepControl{}, [](double, double) { return false; });
  State a = start(), b = start();
  for (double t : {0.1, 0.2, 0.3}) {
    cut.step_to(a, t);
    plain.step_to(b, t);
    EXPECT_EQ(a.t, b.t);
    EXPECT_NEAR(a.t, std::ceil(t / dt - 1e-3) * dt, 1e-15);
    EXPECT_NEAR(a.u[0], b.u[0], 1e-14);
  }
  EXPECT_GT(cut.summary().step_cuts, 0);
}

TEST(FixedStep, TheBudgetAndInputErrorsEndTheRunUncut) {
  StepControl control;
  control.max_steps = 5;
  ToyScheme toy(0.1, control, [](double, double) { return false; });
  State s = start();
  EXPECT_THROW(toy.step_to(s, 1.0), IntegrationError);
  EXPECT_EQ(toy.summary().steps, 5);
  ToyScheme bad(0.1, StepControl{}, [](double t, double) { return t > 0.15; });
  bad.error = [](double) { throw InputError("bad input"); };
  State r = start();
  EXPECT_THROW(bad.step_to(r, 1.0), InputError);
  EXPECT_EQ(bad.summary().step_cuts, 0);
  EXPECT_THROW(ToyScheme(0.1, StepControl{-1, 10, true}, nullptr), InputError);
  EXPECT_THROW(ToyScheme(0.1, StepControl{5, 0, true}, nullptr), InputError);
}

}  // namespace
}  // namespace bbfem
