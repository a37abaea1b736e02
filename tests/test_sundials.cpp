// The SUNDIALS adapters: the 2n x 2n Newton matrices of IDA and ARKODE
// against central differences of their residual / right-hand side on a
// deformed corotational mesh, failures that end in clear exceptions, the
// state semantics of step_to (continue, restart, the same start for both),
// and IDA, ARKODE and full-Newton implicit Euler agreeing on a
// large-rotation run. The condensed linear solver has its own tests
// (test_condensed_solver.cpp).
#include "test_support.hpp"
#include "sundials_fixtures.hpp"
#include <bbfem/integrators/arkode_integrator.hpp>
#include <bbfem/integrators/ida_integrator.hpp>
#include <bbfem/integrators/implicit_euler.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

namespace bbfem {
namespace {

using namespace bbfem::testing;

TEST(Sundials, IdaNewtonMatrixMatchesCentralDifferencesOfTheResidual) {
  DeformedBar bar;
  // Rayleigh damping on, so that D shows up in both blocks of the matrix.
  MechanicalSystem system(bar.model, corotational_exact(0.7, 2e-3), gravity(bar.model));
  const int n = system.size();
  IdaIntegrator ida(system, IdaOptions{});
  Eigen::VectorXd y(2 * n), yp(2 * n);
  y << bar.u, bar.v;
  yp = bbfem_test::random_vector(2 * n, 1) * 3;
  const double cj = 37.5;
  const long fallbacks_before = system.counters().singular_rotations;
  const Eigen::MatrixXd J = ida.newton_matrix(0, y, cj);
  EXPECT_EQ(system.counters().singular_rotations, fallbacks_before) << "the exact tangent fell back to the warped one";
  const double h = 1e-6;
  const auto F_of_y = [&](const Eigen::VectorXd& x) { return ida.residual(0, x, yp); };
  const auto F_of_yp = [&](const Eigen::VectorXd& x) { return ida.residual(0, y, x); };
  const Eigen::MatrixXd dFdy = central_differences(F_of_y, y, h), dFdyp = central_differences(F_of_yp, yp, h);
  const Eigen::MatrixXd fd = dFdy + cj * dFdyp;
  // Exact but for d(D(u) v)/du, which the matrix leaves out by design.
  const Eigen::MatrixXd G = damping_derivative(system, bar.u, bar.v);
  Eigen::MatrixXd J_full = J;
  J_full.bottomLeftCorner(n, n) += G;
  const double error = worst_column_error(J_full, fd);
  EXPECT_GT(G.norm(), 0.0);
  EXPECT_LT(G.norm(), 1e-2 * J.bottomLeftCorner(n, n).norm());
  std::printf("IDA Newton matrix (2n = %d, cj = %g): worst column error against central differences %.2e\n",
              2 * n, cj, error);
  EXPECT_LT(error, 1e-6);
  // The blocks are where the header says they are.
  EXPECT_DOUBLE_EQ(J(0, 0), cj);
  EXPECT_DOUBLE_EQ(J(0, n), -1.0);
  EXPECT_LT((J.topLeftCorner(n, n) - cj * Eigen::MatrixXd::Identity(n, n)).norm(), 1e-14 * cj);
}

TEST(Sundials, ArkodeJacobianAndNewtonMatrixMatchCentralDifferencesOfTheRhs) {
  DeformedBar bar;
  MechanicalSystem system(bar.model, corotational_exact(0.7, 2e-3), gravity(bar.model));
  const int n = system.size();
  ArkodeIntegrator ark(system, ArkodeOptions{});
  Eigen::VectorXd y(2 * n);
  y << bar.u, bar.v;
  const Eigen::MatrixXd J = ark.jacobian(0, y);
  Eigen::MatrixXd fd = central_differences([&](const Eigen::VectorXd& x) { return ark.rhs(0, x); }, y, 1e-6);
  // Exact but for d(D(u) v)/du (the velocity block of the rhs is
  // -(D(u) v + f(u) - f_ext)), which the Jacobian leaves out by design.
  fd.bottomLeftCorner(n, n) += damping_derivative(system, bar.u, bar.v);
  const double error = worst_column_error(J, fd);
  EXPECT_LT(error, 1e-6);

  Eigen::MatrixXd M_big = Eigen::MatrixXd::Identity(2 * n, 2 * n);
  M_big.bottomRightCorner(n, n) = system.mass().to_dense();
  EXPECT_EQ((ark.mass_matrix() - M_big).norm(), 0.0);
  const double gamma = 0.013;
  const Eigen::MatrixXd A = ark.newton_matrix(0, y, gamma);
  const double newton_error = worst_column_error(A, M_big - gamma * fd);
  std::printf("ARKODE (2n = %d): Jacobian error %.2e, Newton matrix (gamma = %g) error %.2e against central "
              "differences\n", 2 * n, error, gamma, newton_error);
  EXPECT_LT(newton_error, 1e-6);
}

/// The message of the failure of integrator.step_to(0.1) from rest, or ""
/// (and a test failure) when it does not fail.
std::string failure_to_reach(TimeIntegrator& integrator, const Eigen::VectorXd& zero) {
  State s{0.0, zero, zero};
  try {
    integrator.step_to(s, 0.1);
  } catch (const IntegrationError& e) {
    EXPECT_LE(s.t, 0.1);
    EXPECT_EQ(e.summary().steps, integrator.summary().steps);
    return e.what();
  }
  ADD_FAILURE() << "expected an exception";
  return "";
}

TEST(Sundials, IdaStepLimitEndsInAnErrorNamingTheFunctionAndCounters) {
  // Tolerances that need far more than 20 steps to reach t = 0.1.
  FallingBar bar;
  IdaOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-13;
  o.max_steps = 20;
  IdaIntegrator ida(bar.system, o);
  const std::string what = failure_to_reach(ida, bar.zero);
  std::printf("%s\n", what.c_str());
  EXPECT_NE(what.find("IDASolve failed with flag -1 (IDA_TOO_MUCH_WORK) at t = "), std::string::npos) << what;
  EXPECT_NE(what.find("after 20 steps"), std::string::npos) << what;
  EXPECT_NE(what.find("Newton iterations"), std::string::npos) << what;
  EXPECT_NE(what.find("error-test failures"), std::string::npos) << what;
}

/// Options for IDA or ARKODE with the given tolerances and limits.
template <typename Options>
Options limits(double rtol, double atol, double max_step, double min_step, long max_steps) {
  Options o;
  o.rtol = rtol;
  o.atol = atol;
  o.max_step = max_step;
  o.min_step = min_step;
  o.max_steps = max_steps;
  return o;
}

TEST(Sundials, MaxStepsIsABudgetForTheWholeRunOverEveryCallAndRestart) {
  // Output intervals of 0.1 ms at rtol 1e-10: every call takes far fewer
  // steps than the budget of 400 (measured below), so a per-call limit
  // would never stop the run.
  FallingBar bar;
  const auto check = [&](auto& integrator, const char* name) {
    State s{0.0, bar.zero, bar.zero};
    int calls = 0;
    long most = 0, before = 0;
    std::string what;
    try {
      for (calls = 1; calls <= 1000; ++calls) {
        integrator.step_to(s, 1e-4 * calls);
        most = std::max(most, integrator.summary().steps - before);
        before = integrator.summary().steps;
      }
    } catch (const IntegrationError& e) {
      what = e.what();
      EXPECT_EQ(e.summary().steps, 400) << name;
    }
    std::printf("%s: at most %ld steps per call; budget spent in call %d: %s\n", name, most, calls, what.c_str());
    EXPECT_LT(most, 200) << name;
    // The budget is the integrator's: restarting from the state it left
    // does not renew it.
    try {
      integrator.step_to(s, s.t + 1e-3);
      ADD_FAILURE() << name << ": a restart after the budget was spent went on";
    } catch (const IntegrationError& e) {
      EXPECT_NE(std::string(e.what()).find("max_steps"), std::string::npos) << e.what();
      EXPECT_EQ(e.summary().steps, 400) << name;
    }
  };
  IdaIntegrator ida(bar.system, limits<IdaOptions>(1e-10, 1e-13, 0, 0, 400));
  check(ida, "IDA");
  ArkodeIntegrator ark(bar.system, limits<ArkodeOptions>(1e-10, 1e-13, 0, 0, 400));
  check(ark, "ARKODE");
}

/// The failure of Integrator(options).step_to(0.1) from rest, and its steps.
template <typename Integrator, typename Options>
std::string failure_with(FallingBar& bar, const Options& options, long* steps) {
  Integrator integrator(bar.system, options);
  const std::string what = failure_to_reach(integrator, bar.zero);
  *steps = integrator.summary().steps;
  std::printf("%s\n", what.c_str());
  return what;
}

TEST(Sundials, RunsThatCannotFinishEndWithAnErrorNamingMaxSteps) {
  FallingBar bar;
  long steps = -1;
  // max_step 1e-12 (ARKODE stepped until killed): refused at once, no step
  // taken.
  std::string what =
      failure_with<ArkodeIntegrator>(bar, limits<ArkodeOptions>(1e-6, 1e-9, 1e-12, 0, 1000000), &steps);
  EXPECT_EQ(what.rfind("ARKODE: max_step = 1e-12 needs at least 1e+11 steps from t = 0 to t = 0.1, more than "
                       "the 1000000 left of the step budget (max_steps 1000000)",
                       0),
            0u)
      << what;
  EXPECT_NE(what.find("integrator.max_steps"), std::string::npos) << what;
  EXPECT_EQ(steps, 0);
  what = failure_with<IdaIntegrator>(bar, limits<IdaOptions>(1e-6, 1e-9, 1e-12, 0, 1000000), &steps);
  EXPECT_EQ(what.rfind("IDA: max_step = 1e-12 needs at least", 0), 0u) << what;
  EXPECT_EQ(steps, 0);

  // rtol 1e-12: steps too small to finish within a budget of 200.
  what = failure_with<IdaIntegrator>(bar, limits<IdaOptions>(1e-12, 1e-15, 0, 0, 200), &steps);
  EXPECT_NE(what.find("IDASolve failed with flag -1 (IDA_TOO_MUCH_WORK)"), std::string::npos) << what;
  EXPECT_NE(what.find("max_steps"), std::string::npos) << what;
  EXPECT_EQ(steps, 200);
  what = failure_with<ArkodeIntegrator>(bar, limits<ArkodeOptions>(1e-12, 1e-15, 0, 0, 200), &steps);
  EXPECT_NE(what.find("ARKStepEvolve failed with flag -1 (ARK_TOO_MUCH_WORK)"), std::string::npos) << what;
  EXPECT_NE(what.find("max_steps"), std::string::npos) << what;
  EXPECT_EQ(steps, 200);
}

TEST(Sundials, AStepThatMustFallBelowMinStepEndsTheRun) {
  // rtol 1e-10 needs steps far below 1e-3 here (about 1e-5, see the budget
  // test above): a floor of 1e-3 makes the error test fail at the floor.
  FallingBar bar;
  long steps = -1;
  const char* floor = "the step is at its floor min_step = 0.001 (integrator.min_step)";
  std::string what = failure_with<IdaIntegrator>(bar, limits<IdaOptions>(1e-10, 1e-13, 0, 1e-3, 1000000), &steps);
  EXPECT_NE(what.find("IDA_ERR_FAIL"), std::string::npos) << what;
  EXPECT_NE(what.find(floor), std::string::npos) << what;
  what = failure_with<ArkodeIntegrator>(bar, limits<ArkodeOptions>(1e-10, 1e-13, 0, 1e-3, 1000000), &steps);
  EXPECT_NE(what.find("ARK_ERR_FAILURE"), std::string::npos) << what;
  EXPECT_NE(what.find(floor), std::string::npos) << what;
}

TEST(Sundials, AbsurdTolerancesEndInAnErrorNamingTheFunction) {
  FallingBar bar;
  IdaOptions o;
  o.rtol = 1e-300;
  o.atol = 1e-300;
  IdaIntegrator ida(bar.system, o);
  State s{0.0, bar.zero, bar.zero};
  try {
    ida.step_to(s, 0.1);
    FAIL() << "expected an exception";
  } catch (const IntegrationError& e) {
    std::printf("%s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("IDASolve failed with flag"), std::string::npos) << e.what();
  }
  ArkodeOptions a;
  a.rtol = 1e-300;
  a.atol = 1e-300;
  ArkodeIntegrator ark(bar.system, a);
  s = State{0.0, bar.zero, bar.zero};
  try {
    ark.step_to(s, 0.1);
    FAIL() << "expected an exception";
  } catch (const IntegrationError& e) {
    std::printf("%s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("ARKStepEvolve failed with flag"), std::string::npos) << e.what();
  }
}

TEST(Sundials, NewtonFailingAtEveryStepSizeEndsInAnErrorWithTheReason) {
  // An inverted start (z mirrored progressively along the bar, z -> z + (0.2
  // - 2 z) x: the elements beyond x = 0.5 are inside out) with no inverted
  // element allowed: every residual evaluation asks for a smaller step until
  // the integrator gives up (ARKODE at once: a failing first right-hand side
  // is not retried). The message names the function, the counters and the
  // reason.
  FallingBar bar;
  Eigen::VectorXd u_full(3 * bar.model.space.num_control_points());
  for (int k = 0; k < bar.model.space.num_control_points(); ++k) {
    const Vec3& X = bar.model.space.rest_positions[k];
    u_full.segment<3>(3 * k) = Vec3(0, 0, 0.2 - 2 * X.z()) * X.x();  // z -> -z away from the wall
  }
  const Eigen::VectorXd u0 = restrict_to_free(bar.model, u_full);
  IdaOptions o;
  o.max_inverted_elements = 0;
  IdaIntegrator ida(bar.system, o);
  State s{0.0, u0, bar.zero};
  try {
    ida.step_to(s, 0.01);
    FAIL() << "expected an exception";
  } catch (const IntegrationError& e) {
    const std::string what = e.what();
    std::printf("%s\n", what.c_str());
    EXPECT_NE(what.find("IDASolve failed with flag"), std::string::npos) << what;
    EXPECT_NE(what.find("inverted elements (at most 0 allowed)"), std::string::npos) << what;
  }
  ArkodeOptions a;
  a.max_inverted_elements = 0;
  ArkodeIntegrator ark(bar.system, a);
  s = State{0.0, u0, bar.zero};
  try {
    ark.step_to(s, 0.01);
    FAIL() << "expected an exception";
  } catch (const IntegrationError& e) {
    const std::string what = e.what();
    std::printf("%s\n", what.c_str());
    EXPECT_NE(what.find("ARKStepEvolve failed with flag"), std::string::npos) << what;
    EXPECT_NE(what.find("inverted elements (at most 0 allowed)"), std::string::npos) << what;
  }
}

TEST(Sundials, UnknownTableIsAnErrorNamingTheKey) {
  FallingBar bar;
  ArkodeOptions a;
  a.table = "ARKODE_RK4";
  try {
    ArkodeIntegrator ark(bar.system, a);
    FAIL() << "expected an exception";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("ArkodeOptions::table: unknown implicit Butcher table 'ARKODE_RK4'", 0), 0u) << what;
    EXPECT_EQ(e.key(), "table");
    EXPECT_NE(what.find("ARKODE_ESDIRK436L2SA_6_3_4"), std::string::npos) << what;
  }
  for (const std::string& name : arkode_implicit_tables()) {
    a.table = name;
    EXPECT_NO_THROW(ArkodeIntegrator(bar.system, a)) << name;
  }
}

TEST(Sundials, OptionsAreKeptAndInvalidOnesAreErrorsNamingTheOption) {
  FallingBar bar;
  IdaOptions o;
  o.rtol = 1e-5;
  o.max_order = 3;
  IdaIntegrator ida(bar.system, o);
  EXPECT_EQ(ida.method(), "ida");
  EXPECT_EQ(ida.options().max_order, 3);
  EXPECT_EQ(ida.options().rtol, 1e-5);
  EXPECT_FALSE(ida.options().full2n);
  ArkodeOptions a;
  a.table = "ARKODE_SDIRK_2_1_2";
  ArkodeIntegrator ark(bar.system, a);
  EXPECT_EQ(ark.method(), "arkode");
  EXPECT_EQ(ark.options().table, "ARKODE_SDIRK_2_1_2");
  EXPECT_EQ(ark.order(), 2);

  const auto ida_error = [&](const IdaOptions& bad) {
    try {
      IdaIntegrator i(bar.system, bad);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const auto ark_error = [&](const ArkodeOptions& bad) {
    try {
      ArkodeIntegrator i(bar.system, bad);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  IdaOptions bad_ida;
  bad_ida.max_order = 6;
  EXPECT_EQ(ida_error(bad_ida).rfind("IdaOptions::max_order: ", 0), 0u) << ida_error(bad_ida);
  bad_ida = IdaOptions{};
  bad_ida.atol = 0;
  EXPECT_EQ(ida_error(bad_ida).rfind("IdaOptions::atol: ", 0), 0u) << ida_error(bad_ida);
  ArkodeOptions bad_ark;
  bad_ark.rtol = -1;
  EXPECT_EQ(ark_error(bad_ark).rfind("ArkodeOptions::rtol: ", 0), 0u) << ark_error(bad_ark);
  bad_ark = ArkodeOptions{};
  bad_ark.max_steps = 0;
  EXPECT_EQ(ark_error(bad_ark).rfind("ArkodeOptions::max_steps: ", 0), 0u) << ark_error(bad_ark);
  bad_ark = ArkodeOptions{};
  bad_ark.min_step = -1;
  EXPECT_EQ(ark_error(bad_ark).rfind("ArkodeOptions::min_step: ", 0), 0u) << ark_error(bad_ark);
  bad_ida = IdaOptions{};
  bad_ida.max_step = 1e-4;
  bad_ida.min_step = 1e-3;
  EXPECT_EQ(ida_error(bad_ida).rfind("IdaOptions::min_step: must be <= max_step", 0), 0u) << ida_error(bad_ida);
  bad_ida = IdaOptions{};
  bad_ida.max_steps = 0;
  EXPECT_EQ(ida_error(bad_ida).rfind("IdaOptions::max_steps: ", 0), 0u) << ida_error(bad_ida);
  bad_ark = ArkodeOptions{};
  bad_ark.fixed_step = -1e-3;
  EXPECT_EQ(ark_error(bad_ark).rfind("ArkodeOptions::fixed_step: ", 0), 0u) << ark_error(bad_ark);
}

TEST(Sundials, IdaArkodeAndImplicitEulerAgreeOnALargeRotationRun) {
  const double end = 0.2;
  FallingBar bar;
  const int n = bar.system.size();
  Eigen::VectorXd u_ida, v_ida, u_ark, v_ark, u_direct, v_direct;
  IntegratorSummary st_ida, st_ark, st_direct;
  // Rotation refreshes of each integrator's run (the counter is the shared
  // system's).
  long rot_ida = 0, rot_ark = 0, rot_eul = 0;
  const auto rotations = [&] { return bar.system.counters().rotation_updates; };
  {
    // An output on the way must not matter: the run below reaches 0.1
    // with no output before it, this one with one at 0.05 (half the cost of
    // repeating the whole run).
    IdaOptions o;
    o.rtol = 1e-8;
    o.atol = 1e-10;
    o.atol_velocity = 1e-10;  // the velocities, where the fast modes show, held as tightly
    IdaIntegrator ida(bar.system, o);
    State s{0.0, bar.zero, bar.zero};
    ida.step_to(s, 0.05);
    ida.step_to(s, 0.1);
    u_direct = s.u;
    v_direct = s.v;
    st_direct = ida.summary();
  }
  Eigen::VectorXd u_mid, v_mid;
  long steps_mid = 0, newton_mid = 0;
  {
    const long before = rotations();
    IdaOptions o;
    o.rtol = 1e-8;
    o.atol = 1e-10;
    o.atol_velocity = 1e-10;  // the velocities, where the fast modes show, held as tightly
    IdaIntegrator ida(bar.system, o);
    State s{0.0, bar.zero, bar.zero};
    ida.step_to(s, 0.1);  // an output on the way must not matter
    u_mid = s.u;
    v_mid = s.v;
    steps_mid = ida.summary().steps;
    newton_mid = ida.summary().newton_iterations;
    ida.step_to(s, end);
    EXPECT_DOUBLE_EQ(s.t, end);
    u_ida = s.u;
    v_ida = s.v;
    st_ida = ida.summary();
    EXPECT_EQ(st_ida.restarts, 0);
    rot_ida = rotations() - before;
  }
  {
    const long before = rotations();
    ArkodeOptions o;
    o.rtol = 1e-8;
    o.atol = 1e-10;
    o.atol_velocity = 1e-10;  // the velocities, where the fast modes show, held as tightly
    ArkodeIntegrator ark(bar.system, o);
    State s{0.0, bar.zero, bar.zero};
    ark.step_to(s, 0.1);
    ark.step_to(s, end);
    u_ark = s.u;
    v_ark = s.v;
    st_ark = ark.summary();
    rot_ark = rotations() - before;
  }
  // Implicit Euler is first order and damps what it does not resolve: at
  // h = 1e-4 its error in this motion is of order omega h for the modes
  // that carry it (omega_1 h ~ 5e-4; the faster modes that gravity's sudden
  // start excites are damped away). Measured: 3e-4 of the displacement; it
  // is held to 2e-3, IDA against ARKODE at rtol 1e-8 to 1e-6 (measured 3e-8;
  // the velocities, where the fast modes show, 3e-6, held to 3e-5, with
  // atol_velocity = atol: the default, 150 times larger here, leaves the
  // fast modes' velocities to each integrator's own damping, 5e-5 apart).
  Eigen::VectorXd u_eul = bar.zero, v_eul = bar.zero;
  auto klu = make_klu_solver();
  ImplicitEulerOptions stepping;  // full Newton, 20 iterations
  stepping.dt = 1e-4;
  stepping.full_newton = true;
  stepping.tol = 1e-10;
  ImplicitEuler euler(bar.system, stepping);
  const long before = rotations();
  for (int k = 0; k < 2000; ++k) euler.step(u_eul, v_eul);
  rot_eul = rotations() - before;
  const double scale = u_ida.norm();
  const double ida_ark = (u_ida - u_ark).norm() / scale, eul_ida = (u_eul - u_ida).norm() / scale;
  const double v_ida_ark = (v_ida - v_ark).norm() / v_ida.norm();
  // The tip: node with the largest displacement.
  Eigen::Index tip;
  u_ida.cwiseAbs().maxCoeff(&tip);
  std::printf("falling bar, t = %g: max |u| = %.4f; relative differences: IDA-ARKODE u %.2e v %.2e, "
              "Euler(h=1e-4)-IDA %.2e\n", end, u_ida.cwiseAbs().maxCoeff(), ida_ark, v_ida_ark, eul_ida);
  std::printf("  IDA: %ld steps, %ld Newton iterations, %ld Jacobians; ARKODE: %ld steps, %ld Newton iterations, "
              "%ld Jacobians\n", st_ida.steps, st_ida.newton_iterations, st_ida.jacobian_evaluations, st_ark.steps,
              st_ark.newton_iterations, st_ark.jacobian_evaluations);
  EXPECT_GT(u_ida.cwiseAbs().maxCoeff(), 0.1);  // a large motion
  EXPECT_LT(ida_ark, 1e-6);
  EXPECT_LT(v_ida_ark, 3e-5);
  EXPECT_LT(eul_ida, 2e-3);
  // The output at 0.05 changed nothing: IDA steps past it and interpolates,
  // so the step sequence is the same. Measured: the same steps and Newton
  // iterations, and identical states (difference 0); bound 1e-14.
  const double output_effect = (u_mid - u_direct).norm() / u_mid.norm();
  const double output_effect_v = (v_mid - v_direct).norm() / v_mid.norm();
  std::printf("  IDA to 0.1 without and with an output at 0.05: %ld and %ld steps, %ld and %ld Newton iterations; "
              "relative differences u %.2e v %.2e\n", steps_mid, st_direct.steps, newton_mid,
              st_direct.newton_iterations, output_effect, output_effect_v);
  EXPECT_EQ(st_direct.steps, steps_mid);
  EXPECT_EQ(st_direct.newton_iterations, newton_mid);
  EXPECT_LT(output_effect, 1e-14);
  EXPECT_LT(output_effect_v, 1e-14);
  std::printf("  rotation refreshes: IDA %ld, ARKODE %ld, implicit Euler %ld (%ld Newton iterations)\n", rot_ida,
              rot_ark, rot_eul, euler.stats().newton_iterations);
  // Every residual / right-hand side evaluation refreshed the rotations:
  // at least once per Newton iteration, in each integrator's own run
  // (measured: IDA 38311 for 38290 iterations, ARKODE 32797 for 22775,
  // implicit Euler 7996 for 3998).
  EXPECT_GE(rot_ida, st_ida.newton_iterations);
  EXPECT_GE(rot_ark, st_ark.newton_iterations);
  EXPECT_GE(rot_eul, euler.stats().newton_iterations);
  (void)n;
}

TEST(Sundials, JacobianEveryStepRebuildsTheNewtonMatrixAtEveryStep) {
  FallingBar bar;
  State s{0.0, bar.zero, bar.zero};
  IdaOptions o;
  IdaIntegrator lazy(bar.system, o);
  lazy.step_to(s, 0.02);
  o.jacobian_every_step = true;
  IdaIntegrator eager(bar.system, o);
  s = State{0.0, bar.zero, bar.zero};
  eager.step_to(s, 0.02);
  const IntegratorSummary l = lazy.summary(), e = eager.summary();
  std::printf("IDA Jacobians: %ld in %ld steps (SUNDIALS' policy), %ld in %ld steps (every step)\n",
              l.jacobian_evaluations, l.steps, e.jacobian_evaluations, e.steps);
  EXPECT_LT(l.jacobian_evaluations, l.steps / 4);
  EXPECT_GE(e.jacobian_evaluations, e.steps);
  // The condensed solver factors exactly when IDA sets up.
  EXPECT_EQ(e.linear_setups, e.jacobian_evaluations);
  EXPECT_EQ(l.linear_setups, l.jacobian_evaluations);

  ArkodeOptions a;
  ArkodeIntegrator ark_lazy(bar.system, a);
  s = State{0.0, bar.zero, bar.zero};
  ark_lazy.step_to(s, 0.02);
  a.jacobian_every_step = true;
  ArkodeIntegrator ark_eager(bar.system, a);
  s = State{0.0, bar.zero, bar.zero};
  ark_eager.step_to(s, 0.02);
  const IntegratorSummary al = ark_lazy.summary(), ae = ark_eager.summary();
  std::printf("ARKODE Jacobians: %ld in %ld steps (SUNDIALS' policy), %ld in %ld steps (every step)\n",
              al.jacobian_evaluations, al.steps, ae.jacobian_evaluations, ae.steps);
  EXPECT_LT(al.jacobian_evaluations, al.steps);
  EXPECT_GE(ae.jacobian_evaluations, ae.steps);
}


TEST(Sundials, DissipatedEnergyClosesTheEnergyBalanceOfDampedSteppers) {
  // The damping work is integrated over every internal step (Gauss on the
  // dense output), so the balance holds to the integration tolerance at any
  // output time, however the output times cut the steps.
  FallingBar bar(2.0, 0.002);
  IdaOptions ida_options;
  ArkodeOptions ark_options;
  ida_options.rtol = ark_options.rtol = 1e-6;
  ida_options.atol = ark_options.atol = 1e-9;
  const auto make = [&](bool ida) -> std::unique_ptr<TimeIntegrator> {
    if (ida) return std::make_unique<IdaIntegrator>(bar.system, ida_options);
    return std::make_unique<ArkodeIntegrator>(bar.system, ark_options);
  };
  for (bool ida : {true, false}) {
    auto integrator = make(ida);
    auto once = make(ida);
    State s{0.0, bar.zero, bar.zero}, s1 = s;
    double worst = 0, kinetic = 0, previous = 0;
    for (int k = 1; k <= 10; ++k) {
      integrator->step_to(s, 0.0137 * k);  // cuts steps anywhere
      worst = std::max(worst, std::abs(bar.balance(s.u, s.v, integrator->dissipated())));
      kinetic = std::max(kinetic, bar.system.kinetic_energy(s.v));
      EXPECT_GT(integrator->dissipated(), previous);
      previous = integrator->dissipated();
    }
    once->step_to(s1, 0.0137 * 10);
    std::printf("%s: energy balance error %.2e of the largest kinetic energy %.3g J; dissipated %.6g J "
                "(one output: %.6g J)\n",
                integrator->method().c_str(), worst / kinetic, kinetic, integrator->dissipated(), once->dissipated());
    EXPECT_LT(worst, 1e-5 * kinetic) << integrator->method();
    EXPECT_NEAR(once->dissipated(), integrator->dissipated(), 1e-6 * integrator->dissipated()) << integrator->method();
  }
  // Implicit Euler books h v+ . D(u+) v+ per step; its own numerical
  // dissipation comes on top, so the balance only decreases.
  auto klu = make_klu_solver();
  const double h = 0.005;
  ImplicitEulerOptions stepping;  // full Newton, tol 1e-8, 20 iterations
  stepping.dt = h;
  stepping.full_newton = true;
  ImplicitEuler euler(bar.system, stepping);
  Eigen::VectorXd u = bar.zero, v = bar.zero;
  double dissipated = 0;
  for (int k = 0; k < 20; ++k) {
    euler.step(u, v);
    dissipated += h * bar.system.dissipation_power(u, v);
  }
  EXPECT_GT(dissipated, 0);
  EXPECT_LE(bar.balance(u, v, dissipated), 0);
}

TEST(Sundials, DampedSteppingKeepsTheStepLimitAndItsMessage) {
  // With damping IDA and ARKODE step one internal step at a time: the step
  // budget and its message stay those of the normal mode.
  FallingBar bar(2.0, 0.002);
  IdaOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-13;
  o.max_steps = 20;
  IdaIntegrator ida(bar.system, o);
  std::string what = failure_to_reach(ida, bar.zero);
  EXPECT_NE(what.find("IDASolve failed with flag -1 (IDA_TOO_MUCH_WORK) at t = "), std::string::npos) << what;
  EXPECT_NE(what.find("after 20 steps"), std::string::npos) << what;
  ArkodeOptions a;
  a.rtol = 1e-10;
  a.atol = 1e-13;
  a.max_steps = 20;
  ArkodeIntegrator ark(bar.system, a);
  what = failure_to_reach(ark, bar.zero);
  EXPECT_NE(what.find("ARKStepEvolve failed with flag -1 (ARK_TOO_MUCH_WORK) at t = "), std::string::npos) << what;
  EXPECT_NE(what.find("after 20 steps"), std::string::npos) << what;
}

/// Relative difference |a - b| / |b|.
double relative(const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return (a - b).norm() / b.norm(); }

template <typename Integrator, typename Options>
void expect_continuation_and_restart(FallingBar& bar, const Options& options) {
  // Continuing: the state the last call returned, passed back, continues
  // (history and step size kept), so two calls give one call's result: to
  // round-off for IDA, whose output is its interpolating polynomial;
  // ARKODE's Hermite dense output of degree > 3 evaluates fi, which may
  // nudge a later error test (measured: one step more, 2e-10 relative). A
  // fresh start at the intermediate state instead differs at the tolerance.
  Integrator split(bar.system, options), whole(bar.system, options), fresh(bar.system, options);
  State s{0.0, bar.zero, bar.zero}, w = s;
  split.step_to(s, 0.03);
  State f = s;
  split.step_to(s, 0.06);
  whole.step_to(w, 0.06);
  fresh.step_to(f, 0.06);
  EXPECT_EQ(split.summary().restarts, 0);
  EXPECT_NEAR(split.summary().steps, whole.summary().steps, 2);
  const double continued = relative(s.u, w.u), started_fresh = relative(f.u, w.u);
  EXPECT_LT(continued, 1e-8);

  // A copy of that state is the same state: still no restart.
  State copy = s;
  split.step_to(copy, 0.08);
  EXPECT_EQ(split.summary().restarts, 0);

  // Any other state starts afresh from it: back to t = 0 (the same initial
  // value problem, so the same answer), and a perturbed velocity.
  const long steps_before = split.summary().steps;
  State again{0.0, bar.zero, bar.zero};
  split.step_to(again, 0.06);
  EXPECT_EQ(split.summary().restarts, 1);
  EXPECT_GT(split.summary().steps, steps_before);  // counters stay cumulative
  const double restarted = relative(again.u, w.u);
  EXPECT_LT(restarted, 1e-9);
  State kicked = again;
  kicked.v[0] += 1e-3;
  split.step_to(kicked, 0.07);
  EXPECT_EQ(split.summary().restarts, 2);
  std::printf("%s: at t = 0.06, split in two calls vs one call %.1e, a fresh start at t = 0.03 vs one call %.1e, "
              "restarted from t = 0 vs the first run %.1e (relative |u|)\n",
              split.method().c_str(), continued, started_fresh, restarted);

  // step_to to the state's own time returns it unchanged.
  State same = kicked;
  split.step_to(same, same.t);
  EXPECT_EQ(same.u, kicked.u);
  // Errors a caller can fix.
  State wrong{0.0, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)};
  EXPECT_THROW(split.step_to(wrong, 0.1), InputError);
  State late = kicked;
  EXPECT_THROW(split.step_to(late, kicked.t - 0.01), InputError);
}

TEST(Sundials, StepToContinuesFromItsOwnStateAndRestartsFromAnyOther) {
  // The nudge of ARKODE's dense output is of the order of the velocity
  // tolerance: with atol_velocity = atol it measured 2e-10 (bound 1e-8),
  // with the default atol_velocity (150 times larger on this bar) 2e-8.
  FallingBar bar;
  IdaOptions ida;
  ida.atol_velocity = ida.atol;
  expect_continuation_and_restart<IdaIntegrator>(bar, ida);
  ArkodeOptions ark;
  ark.atol_velocity = ark.atol;
  expect_continuation_and_restart<ArkodeIntegrator>(bar, ark);
}

TEST(Sundials, IdaAndArkodeStartTheSameFromANonZeroState) {
  // The regression of issue 9: both take their initial value from the state
  // given to step_to (a bent and moving bar), so their first steps agree to
  // the tolerance.
  FallingBar bar;
  Eigen::VectorXd u_full(3 * bar.model.space.num_control_points()), v_full(u_full.size());
  for (int k = 0; k < bar.model.space.num_control_points(); ++k) {
    const Vec3& X = bar.model.space.rest_positions[k];
    u_full.segment<3>(3 * k) = Vec3(0, 0, -0.05 * X.x() * X.x());
    v_full.segment<3>(3 * k) = Vec3(0, 0.3 * X.x(), 0);
  }
  const Eigen::VectorXd u0 = restrict_to_free(bar.model, u_full), v0 = restrict_to_free(bar.model, v_full);
  IdaOptions o;
  ArkodeOptions a;
  o.rtol = a.rtol = 1e-7;
  o.atol = a.atol = 1e-10;
  IdaIntegrator ida(bar.system, o);
  ArkodeIntegrator ark(bar.system, a);
  State si{0.0, u0, v0}, sa{0.0, u0, v0};
  ida.step_to(si, 0.01);
  ark.step_to(sa, 0.01);
  const double moved = relative(si.u, u0);
  const double apart = relative(si.u, sa.u);
  std::printf("from a non-zero state: |u(0.01) - u0| / |u0| = %.3f, IDA vs ARKODE |u(0.01)| relative %.1e\n",
              moved, apart);
  EXPECT_GT(moved, 0.01);  // the initial velocity and gravity did move it
  EXPECT_LT(apart, 1e-5);
  EXPECT_LT(relative(si.v, sa.v), 1e-4);
}

TEST(Sundials, RecoverableFailuresRetryWithASmallerStep) {
  // A free cube squashed to 0.3 of its height and released, with no
  // inverted element allowed: the solution stays uninverted, but a far too
  // large first step throws Newton iterates inside out. Those evaluations
  // throw StateError (the one recoverable error), the residual callback
  // returns +1, and IDA retries with a smaller step and completes. (ARKODE
  // retries the same way inside a stage solve, but a right-hand side it
  // evaluates outside one, at t0 or at the end of an accepted step, cannot
  // be retried: ARK_FIRST_RHSFUNC_ERR / ARK_UNREC_RHSFUNC_ERR end the run,
  // see NewtonFailingAtEveryStepSizeEndsInAnErrorWithTheReason.)
  const Model m = make_model(box_mesh(Vec3(1, 1, 1), {2, 2, 2}), 2,
                             testing::material(MaterialSpec::Model::corotational, 1e5), {});
  MechanicalSystem system(m, testing::corotational_exact(), Eigen::VectorXd::Zero(m.num_free()));
  Eigen::VectorXd u_full(3 * m.space.num_control_points());
  for (int k = 0; k < m.space.num_control_points(); ++k) {
    const Vec3 r = m.space.rest_positions[k] - Vec3(0.5, 0.5, 0.5);
    u_full.segment<3>(3 * k) = Vec3(0, 0, -0.7 * r.z());
  }
  const Eigen::VectorXd u0 = restrict_to_free(m, u_full), v0 = Eigen::VectorXd::Zero(m.num_free());
  const auto inverted = [&](const Eigen::VectorXd& u) {
    const std::vector<double> det = system.det_F(u);
    return std::count_if(det.begin(), det.end(), [](double d) { return d <= 0; });
  };
  ASSERT_EQ(inverted(u0), 0);

  IdaOptions o;
  o.max_inverted_elements = 0;
  o.init_step = 0.05;  // far too large: its Newton iterates invert elements
  o.rtol = 1e-2;
  o.atol = 1e-4;
  IdaIntegrator ida(system, o);
  State s{0.0, u0, v0};
  ida.step_to(s, 0.05);
  const IntegratorSummary si = ida.summary();
  std::printf("IDA: %ld steps, %ld recoverable failures, %ld convergence failures\n", si.steps,
              si.recoverable_failures, si.convergence_failures);
  EXPECT_EQ(s.t, 0.05);
  EXPECT_GE(si.recoverable_failures, 1);
  EXPECT_EQ(inverted(s.u), 0);
}

}  // namespace
}  // namespace bbfem
