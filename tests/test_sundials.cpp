// The SUNDIALS adapters: the 2n x 2n Newton matrices of IDA and ARKODE
// against central differences of their residual / right-hand side on a
// deformed corotational mesh, failures that end in clear exceptions, and
// IDA, ARKODE and full-Newton implicit Euler agreeing on a large-rotation run.
#include "model_fixtures.hpp"
#include <bbfem/integrators/arkode_stepper.hpp>
#include <bbfem/integrators/ida_stepper.hpp>
#include <bbfem/integrators/implicit_euler.hpp>
#include <bbfem/integrators/stepper.hpp>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

namespace bbfem {
namespace {

FixedSpec wall() {
  FixedSpec f;
  f.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
  return f;
}

MaterialSpec material(MaterialSpec::Model model, double young) {
  MaterialSpec m;
  m.model = model;
  m.young = young;
  m.poisson = 0.3;
  m.density = 1000;
  return m;
}

MechanicalOptions corotational_exact(double damping_mass = 0, double damping_stiffness = 0) {
  MechanicalOptions o;
  o.tangent = bbfem::CorotationTangent::exact;
  o.damping_mass = damping_mass;
  o.damping_stiffness = damping_stiffness;
  return o;
}

Eigen::VectorXd gravity(const Model& m) { return restrict_to_free(m, gravity_load(m, Vec3(0, 0, -9.81))); }

/// A P2 bar 1 x 0.3 x 0.3 (3 x 1 x 1 cells) clamped at x = 0, bent through
/// 0.8 rad about y and twisted, plus random noise: every element rotated far
/// from rest but none inverted.
struct DeformedBar {
  Model model = make_model(box_mesh(Vec3(1, 0.3, 0.3), {3, 1, 1}), 2,
                           material(MaterialSpec::Model::corotational, 1e6), {wall()});
  Eigen::VectorXd u, v;
  DeformedBar() {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> noise(-0.02, 0.02);
    Eigen::VectorXd u_full(3 * model.space.num_control_points()), v_full(u_full.size());
    for (int k = 0; k < model.space.num_control_points(); ++k) {
      const Vec3& X = model.space.rest_positions[k];
      const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.8 * X.x(), Vec3::UnitY()) *
                                 Eigen::AngleAxisd(0.5 * X.x(), Vec3::UnitX())).toRotationMatrix();
      u_full.segment<3>(3 * k) = R * X - X + Vec3(noise(rng), noise(rng), noise(rng));
      v_full.segment<3>(3 * k) = Vec3(noise(rng), noise(rng), noise(rng)) * 50;
    }
    u = restrict_to_free(model, u_full);
    v = restrict_to_free(model, v_full);
  }
};

/// max over columns of ||A_j - B_j||_inf / ||B_j||_inf.
double worst_column_error(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  double worst = 0;
  for (int j = 0; j < B.cols(); ++j) {
    const double scale = B.col(j).lpNorm<Eigen::Infinity>();
    worst = std::max(worst, (A.col(j) - B.col(j)).lpNorm<Eigen::Infinity>() / (scale > 0 ? scale : 1.0));
  }
  return worst;
}

/// Central differences of g around x, column by column, with step h * max(1, |x_j|).
template <typename G>
Eigen::MatrixXd central_differences(G&& g, const Eigen::VectorXd& x, double h) {
  const Eigen::VectorXd g0 = g(x);
  Eigen::MatrixXd D(g0.size(), x.size());
  for (int j = 0; j < x.size(); ++j) {
    const double step = h * std::max(1.0, std::abs(x[j]));
    Eigen::VectorXd xp = x, xm = x;
    xp[j] += step;
    xm[j] -= step;
    D.col(j) = (g(xp) - g(xm)) / (2 * step);
  }
  return D;
}

/// d(D(u) v)/du by central differences: the one term the Newton matrices
/// leave out (of order beta |v|, from corotated stiffness damping).
Eigen::MatrixXd damping_derivative(MechanicalSystem& system, const Eigen::VectorXd& u, const Eigen::VectorXd& v) {
  return central_differences(
      [&](const Eigen::VectorXd& x) {
        Eigen::VectorXd Dv;
        system.damping_force(x, v, Dv);
        return Dv;
      },
      u, 1e-6);
}

TEST(Sundials, IdaNewtonMatrixMatchesCentralDifferencesOfTheResidual) {
  DeformedBar bar;
  // Rayleigh damping on, so that D shows up in both blocks of the matrix.
  MechanicalSystem system(bar.model, corotational_exact(0.7, 2e-3), gravity(bar.model));
  const int n = system.size();
  auto klu = make_klu_solver();
  IdaStepper ida(system, *klu, IdaOptions{}, bar.u, bar.v);
  Eigen::VectorXd y(2 * n), yp(2 * n);
  y << bar.u, bar.v;
  yp = Eigen::VectorXd::Random(2 * n) * 3;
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
  ArkodeStepper ark(system, ArkodeOptions{}, bar.u, bar.v);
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

/// The bar of test_implicit_euler: 1 x 0.2 x 0.2, P2, 4 x 1 x 1 cells,
/// clamped at x = 0, E = 1e6 (static sag about 0.4 L: large rotations),
/// optionally with mass and corotated stiffness damping.
struct FallingBar {
  explicit FallingBar(double damping_mass = 0, double damping_stiffness = 0)
      : system(model, corotational_exact(damping_mass, damping_stiffness), gravity(model)) {}
  Model model = make_model(box_mesh(Vec3(1, 0.2, 0.2), {4, 1, 1}), 2,
                           material(MaterialSpec::Model::corotational, 1e6), {wall()});
  MechanicalSystem system;
  Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.num_free());
  /// kinetic + elastic - f_ext . u + dissipated: constant along the exact motion.
  double balance(const Eigen::VectorXd& u, const Eigen::VectorXd& v, double dissipated) {
    return system.kinetic_energy(v) + system.elastic_energy(u) - system.external_force().dot(u) + dissipated;
  }
};

/// The message of the failure of stepper.advance_to(0.1), or "" (and a test
/// failure) when it does not fail.
std::string failure_to_reach(Stepper& stepper) {
  Eigen::VectorXd u, v;
  try {
    stepper.advance_to(0.1, u, v);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an exception";
  return "";
}

TEST(Sundials, IdaStepLimitEndsInAnErrorNamingTheFunctionAndCounters) {
  FallingBar bar;
  auto klu = make_klu_solver();
  IdaOptions o;
  o.max_step = 1e-6;
  o.max_steps = 20;
  IdaStepper ida(bar.system, *klu, o, bar.zero, bar.zero);
  const std::string what = failure_to_reach(ida);
  std::printf("%s\n", what.c_str());
  EXPECT_NE(what.find("IDASolve failed with flag -1 (IDA_TOO_MUCH_WORK) at t = "), std::string::npos) << what;
  EXPECT_NE(what.find("after 20 steps"), std::string::npos) << what;
  EXPECT_NE(what.find("Newton iterations"), std::string::npos) << what;
  EXPECT_NE(what.find("error-test failures"), std::string::npos) << what;
}

TEST(Sundials, AbsurdTolerancesEndInAnErrorNamingTheFunction) {
  FallingBar bar;
  auto klu = make_klu_solver();
  IdaOptions o;
  o.rtol = 1e-300;
  o.atol = 1e-300;
  IdaStepper ida(bar.system, *klu, o, bar.zero, bar.zero);
  Eigen::VectorXd u, v;
  try {
    ida.advance_to(0.1, u, v);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    std::printf("%s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("IDASolve failed with flag"), std::string::npos) << e.what();
  }
  ArkodeOptions a;
  a.rtol = 1e-300;
  a.atol = 1e-300;
  ArkodeStepper ark(bar.system, a, bar.zero, bar.zero);
  try {
    ark.advance_to(0.1, u, v);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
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
  auto klu = make_klu_solver();
  IdaOptions o;
  o.max_inverted_elements = 0;
  IdaStepper ida(bar.system, *klu, o, u0, bar.zero);
  Eigen::VectorXd u, v;
  try {
    ida.advance_to(0.01, u, v);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    std::printf("%s\n", what.c_str());
    EXPECT_NE(what.find("IDASolve failed with flag"), std::string::npos) << what;
    EXPECT_NE(what.find("inverted elements (at most 0 allowed)"), std::string::npos) << what;
  }
  ArkodeOptions a;
  a.max_inverted_elements = 0;
  ArkodeStepper ark(bar.system, a, u0, bar.zero);
  try {
    ark.advance_to(0.01, u, v);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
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
    ArkodeStepper ark(bar.system, a, bar.zero, bar.zero);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("integrator.table: unknown implicit Butcher table 'ARKODE_RK4'", 0), 0u) << what;
    EXPECT_NE(what.find("ARKODE_ESDIRK436L2SA_6_3_4"), std::string::npos) << what;
  }
  for (const std::string& name : arkode_implicit_tables()) {
    a.table = name;
    EXPECT_NO_THROW(ArkodeStepper(bar.system, a, bar.zero, bar.zero)) << name;
  }
}

TEST(Sundials, MakeStepperBuildsBothAdaptersWithTheirSettings) {
  FallingBar bar;
  auto klu = make_klu_solver();
  IntegratorSpec spec;
  spec.method = IntegratorSpec::Method::ida;
  spec.rtol = 1e-5;
  spec.max_order = 3;
  auto ida = make_stepper(spec, bar.system, *klu, bar.zero, bar.zero);
  EXPECT_EQ(ida->method(), "ida");
  EXPECT_EQ(ida->settings()["max_order"], 3);
  EXPECT_EQ(ida->settings()["rtol"], 1e-5);
  spec.method = IntegratorSpec::Method::arkode;
  spec.table = "ARKODE_SDIRK_2_1_2";
  auto ark = make_stepper(spec, bar.system, *klu, bar.zero, bar.zero);
  EXPECT_EQ(ark->method(), "arkode");
  EXPECT_EQ(ark->settings()["table"], "ARKODE_SDIRK_2_1_2");
  EXPECT_EQ(ark->settings()["order"], 2);
}

TEST(Sundials, IdaArkodeAndImplicitEulerAgreeOnALargeRotationRun) {
  const double end = 0.2;
  FallingBar bar;
  const int n = bar.system.size();
  Eigen::VectorXd u_ida, v_ida, u_ark, v_ark;
  StepperStatus st_ida, st_ark;
  {
    auto klu = make_klu_solver();
    IdaOptions o;
    o.rtol = 1e-8;
    o.atol = 1e-10;
    IdaStepper ida(bar.system, *klu, o, bar.zero, bar.zero);
    ida.advance_to(0.1, u_ida, v_ida);  // an output on the way must not matter
    ida.advance_to(end, u_ida, v_ida);
    EXPECT_DOUBLE_EQ(ida.time(), end);
    st_ida = ida.status();
  }
  {
    ArkodeOptions o;
    o.rtol = 1e-8;
    o.atol = 1e-10;
    ArkodeStepper ark(bar.system, o, bar.zero, bar.zero);
    ark.advance_to(0.1, u_ark, v_ark);
    ark.advance_to(end, u_ark, v_ark);
    st_ark = ark.status();
  }
  // Implicit Euler is first order and damps what it does not resolve: at
  // h = 1e-4 its error in this motion is of order omega h for the modes
  // that carry it (omega_1 h ~ 5e-4; the faster modes that gravity's sudden
  // start excites are damped away). Measured: 3e-4 of the displacement; it
  // is held to 2e-3, IDA against ARKODE at rtol 1e-8 to 1e-6 (measured 3e-8;
  // the velocities, where the fast modes show, 3e-6, held to 3e-5).
  Eigen::VectorXd u_eul = bar.zero, v_eul = bar.zero;
  auto klu = make_klu_solver();
  ImplicitEuler euler(bar.system, *klu, {1e-4, true, 1e-10, 20});
  for (int k = 0; k < 2000; ++k) euler.step(u_eul, v_eul);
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
  // Every residual / right-hand side evaluation refreshed the rotations.
  EXPECT_GT(bar.system.counters().rotation_updates, st_ida.newton_iterations + st_ark.newton_iterations);
  (void)n;
}

TEST(Sundials, JacobianEveryStepRebuildsTheNewtonMatrixAtEveryStep) {
  FallingBar bar;
  Eigen::VectorXd u, v;
  auto klu = make_klu_solver();
  IdaOptions o;
  IdaStepper lazy(bar.system, *klu, o, bar.zero, bar.zero);
  lazy.advance_to(0.02, u, v);
  o.jacobian_every_step = true;
  IdaStepper eager(bar.system, *klu, o, bar.zero, bar.zero);
  eager.advance_to(0.02, u, v);
  const StepperStatus l = lazy.status(), e = eager.status();
  std::printf("IDA Jacobians: %ld in %ld steps (SUNDIALS' policy), %ld in %ld steps (every step)\n",
              l.jacobian_evaluations, l.steps, e.jacobian_evaluations, e.steps);
  EXPECT_LT(l.jacobian_evaluations, l.steps / 4);
  EXPECT_GE(e.jacobian_evaluations, e.steps);
  EXPECT_EQ(eager.settings()["jacobian"], "every step");

  ArkodeOptions a;
  ArkodeStepper ark_lazy(bar.system, a, bar.zero, bar.zero);
  ark_lazy.advance_to(0.02, u, v);
  a.jacobian_every_step = true;
  ArkodeStepper ark_eager(bar.system, a, bar.zero, bar.zero);
  ark_eager.advance_to(0.02, u, v);
  const StepperStatus al = ark_lazy.status(), ae = ark_eager.status();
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
  auto klu = make_klu_solver();
  IntegratorSpec spec;
  spec.rtol = 1e-6;
  spec.atol = 1e-9;
  for (auto method : {IntegratorSpec::Method::ida, IntegratorSpec::Method::arkode}) {
    spec.method = method;
    auto stepper = make_stepper(spec, bar.system, *klu, bar.zero, bar.zero);
    auto once = make_stepper(spec, bar.system, *klu, bar.zero, bar.zero);
    Eigen::VectorXd u = bar.zero, v = bar.zero, u1, v1;
    double worst = 0, kinetic = 0, previous = 0;
    for (int k = 1; k <= 10; ++k) {
      stepper->advance_to(0.0137 * k, u, v);  // cuts steps anywhere
      worst = std::max(worst, std::abs(bar.balance(u, v, stepper->dissipated())));
      kinetic = std::max(kinetic, bar.system.kinetic_energy(v));
      EXPECT_GT(stepper->dissipated(), previous);
      previous = stepper->dissipated();
    }
    once->advance_to(0.0137 * 10, u1, v1);
    std::printf("%s: energy balance error %.2e of the largest kinetic energy %.3g J; dissipated %.6g J "
                "(one output: %.6g J)\n",
                stepper->method().c_str(), worst / kinetic, kinetic, stepper->dissipated(), once->dissipated());
    EXPECT_LT(worst, 1e-5 * kinetic) << stepper->method();
    EXPECT_NEAR(once->dissipated(), stepper->dissipated(), 1e-6 * stepper->dissipated()) << stepper->method();
  }
  // Implicit Euler books h v+ . D(u+) v+ per step; its own numerical
  // dissipation comes on top, so the balance only decreases.
  spec.method = IntegratorSpec::Method::implicit_euler;
  spec.dt = 0.005;
  spec.newton = IntegratorSpec::Newton::full;
  auto euler = make_stepper(spec, bar.system, *klu, bar.zero, bar.zero);
  Eigen::VectorXd u = bar.zero, v = bar.zero;
  euler->advance_to(0.1, u, v);
  EXPECT_GT(euler->dissipated(), 0);
  EXPECT_LE(bar.balance(u, v, euler->dissipated()), 0);
}

TEST(Sundials, DampedSteppingKeepsTheStepLimitAndItsMessage) {
  // With damping IDA and ARKODE step one internal step at a time: the step
  // limit per advance_to and its message stay those of the normal mode.
  FallingBar bar(2.0, 0.002);
  auto klu = make_klu_solver();
  IdaOptions o;
  o.max_step = 1e-6;
  o.max_steps = 20;
  IdaStepper ida(bar.system, *klu, o, bar.zero, bar.zero);
  std::string what = failure_to_reach(ida);
  EXPECT_NE(what.find("IDASolve failed with flag -1 (IDA_TOO_MUCH_WORK) at t = "), std::string::npos) << what;
  EXPECT_NE(what.find("after 20 steps"), std::string::npos) << what;
  ArkodeOptions a;
  a.max_step = 1e-6;
  a.max_steps = 20;
  ArkodeStepper ark(bar.system, a, bar.zero, bar.zero);
  what = failure_to_reach(ark);
  EXPECT_NE(what.find("ARKStepEvolve failed with flag -1 (ARK_TOO_MUCH_WORK) at t = "), std::string::npos) << what;
  EXPECT_NE(what.find("after 20 steps"), std::string::npos) << what;
}

}  // namespace
}  // namespace bbfem
