// Orders of accuracy of the time integrators on a problem with a closed-form
// solution posed through the same MechanicalSystem (one free vibration mode
// of a small linear mesh), and the first bending frequency of a cantilever
// released under gravity against Euler-Bernoulli theory, with IDA and ARKODE.
#include <bbfem/integrators/arkode_integrator.hpp>
#include <bbfem/integrators/ida_integrator.hpp>
#include <bbfem/integrators/implicit_euler.hpp>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace bbfem {
namespace {

const double kPi = 3.14159265358979323846;

FixedSpec wall() {
  FixedSpec f;
  f.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
  return f;
}

/// The first free vibration mode of a P1 bar 1 x 0.2 x 0.2 (4 x 1 x 1
/// cells, clamped at x = 0, linear, undamped): K phi = omega^2 M phi on the
/// free DOFs. The semi-discrete solution from u0 = phi, v0 = 0 is exactly
/// u(t) = phi cos(omega t), and every integrator here keeps the modes apart
/// (its update is a rational function of M^{-1} K), so the measured error is
/// the integrator's error on that one scalar oscillator.
struct Mode {
  Model model;
  Eigen::VectorXd phi;
  double omega = 0;
  Mode() {
    MaterialSpec mat;
    mat.young = 1e6;
    model = make_model(box_mesh(Vec3(1, 0.2, 0.2), {4, 1, 1}), 1, mat, {wall()});
    CscMatrix K, M;
    assemble_stiffness(model, K);
    assemble_mass(model, M);
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(K.to_dense(), M.to_dense());
    omega = std::sqrt(eig.eigenvalues()[0]);
    phi = eig.eigenvectors().col(0);
    phi *= 0.01 / phi.cwiseAbs().maxCoeff();  // 1 cm at the tip
  }
  double period() const { return 2 * kPi / omega; }
  /// Relative error of the state after one period, where u = phi and v = 0:
  /// sqrt(|u - phi|^2 + |v / omega|^2) / |phi|. The velocity matters: at
  /// t = T a phase error d changes u only by phi (1 - cos d) = O(d^2), so u
  /// alone would show a higher order than the method's (order 5 for
  /// ESDIRK436L2SA, whose amplitude error is O(h^5)).
  double error(const Eigen::VectorXd& u, const Eigen::VectorXd& v) const {
    return std::sqrt((u - phi).squaredNorm() + (v / omega).squaredNorm()) / phi.norm();
  }
};

/// The state error after one period in N steps.
using Run = std::function<double(const Mode&, int N)>;

double measure_order(const char* name, const Mode& mode, const Run& run, const std::vector<int>& steps,
                     double expected) {
  std::vector<double> errors;
  for (int N : steps) errors.push_back(run(mode, N));
  std::printf("%-40s", name);
  for (std::size_t k = 0; k < steps.size(); ++k) std::printf("  N=%-4d err %.3e", steps[k], errors[k]);
  double worst = expected;
  for (std::size_t k = 1; k < steps.size(); ++k) {
    const double order = std::log(errors[k - 1] / errors[k]) / std::log(double(steps[k]) / steps[k - 1]);
    std::printf("  order %.3f", order);
    if (std::abs(order - expected) > std::abs(worst - expected)) worst = order;
  }
  std::printf("\n");
  return worst;
}

double implicit_euler_error(const Mode& m, int N) {
  MechanicalSystem s(m.model, MechanicalOptions{}, Eigen::VectorXd::Zero(m.model.num_free()));
  ImplicitEulerOptions stepping;  // the linearized scheme
  stepping.dt = m.period() / N;
  ImplicitEuler euler(s, stepping);
  Eigen::VectorXd u = m.phi, v = Eigen::VectorXd::Zero(u.size());
  for (int k = 0; k < N; ++k) euler.step(u, v);
  return m.error(u, v);
}

double arkode_error(const Mode& m, int N, const std::string& table) {
  MechanicalSystem s(m.model, MechanicalOptions{}, Eigen::VectorXd::Zero(m.model.num_free()));
  ArkodeOptions o;
  o.table = table;
  o.fixed_step = m.period() / N;
  ArkodeIntegrator ark(s, o);
  State state{0.0, m.phi, Eigen::VectorXd::Zero(m.phi.size())};
  ark.step_to(state, m.period());
  const Eigen::VectorXd &u = state.u, &v = state.v;
  const IntegratorSummary st = ark.summary();
  EXPECT_NEAR(st.steps, N, 1) << "fixed steps expected";
  EXPECT_NEAR(st.last_step, o.fixed_step, 1e-12 * o.fixed_step);
  return m.error(u, v);
}

/// IDA has no fixed-step mode. It is emulated: initial and maximum step h,
/// tolerances so loose (1e6) that the error test never fails and the step
/// controller always asks for more than h (so h is kept), and a Newton
/// matrix rebuilt at every step (jacobian_every_step), so that the single
/// Newton iteration the loose convergence test accepts solves this linear
/// problem exactly. The step count and the last step and order confirm that
/// every step was h at the requested order (after IDA's usual start at
/// order 1, which costs O(h^2) and so does not spoil order 2).
double ida_error(const Mode& m, int N, int order) {
  MechanicalSystem s(m.model, MechanicalOptions{}, Eigen::VectorXd::Zero(m.model.num_free()));
  IdaOptions o;
  const double h = m.period() / N;
  o.max_order = order;
  o.init_step = h;
  o.max_step = h;
  o.rtol = 1e6;
  o.atol = 1e6;
  o.jacobian_every_step = true;
  IdaIntegrator ida(s, o);
  State state{0.0, m.phi, Eigen::VectorXd::Zero(m.phi.size())};
  ida.step_to(state, m.period());
  const Eigen::VectorXd &u = state.u, &v = state.v;
  const IntegratorSummary st = ida.summary();
  EXPECT_NEAR(st.steps, N, 1) << "fixed steps expected";
  EXPECT_NEAR(st.last_step, h, 1e-9 * h);
  EXPECT_EQ(st.last_order, order);
  EXPECT_EQ(st.error_test_failures, 0);
  return m.error(u, v);
}

TEST(IntegratorOrder, ImplicitEulerIsFirstOrder) {
  const Mode mode;
  // Errors 5e-2 .. 1e-2: first order needs N >> 2 pi^2 for the amplitude
  // decay exp(-2 pi^2 / N) to be in its linear regime.
  const double order = measure_order("implicit Euler", mode, implicit_euler_error, {400, 800, 1600}, 1.0);
  EXPECT_NEAR(order, 1.0, 0.15);
}

TEST(IntegratorOrder, ArkodeTablesHaveTheirNominalOrders) {
  const Mode mode;
  struct Case {
    const char* table;
    int order;
    std::vector<int> steps;  // errors between about 1e-3 and 1e-9
  };
  const Case cases[] = {{"ARKODE_ESDIRK436L2SA_6_3_4", 4, {16, 32, 64}},  // the default
                        {"ARKODE_SDIRK_2_1_2", 2, {64, 128, 256}},
                        {"ARKODE_ESDIRK324L2SA_4_2_3", 3, {32, 64, 128}},
                        {"ARKODE_ESDIRK547L2SA_7_4_5", 5, {8, 16, 32}}};
  for (const Case& c : cases) {
    const std::string name = std::string(c.table) + " (fixed h)";
    const double order = measure_order(name.c_str(), mode,
                                       [&](const Mode& m, int N) { return arkode_error(m, N, c.table); }, c.steps,
                                       c.order);
    EXPECT_NEAR(order, c.order, 0.3) << c.table;
  }
}

TEST(IntegratorOrder, IdaBdf1AndBdf2HaveTheirOrders) {
  const Mode mode;
  const double order1 = measure_order("IDA BDF1 (emulated fixed h)", mode,
                                      [](const Mode& m, int N) { return ida_error(m, N, 1); }, {400, 800, 1600}, 1.0);
  EXPECT_NEAR(order1, 1.0, 0.15);
  const double order2 = measure_order("IDA BDF2 (emulated fixed h)", mode,
                                      [](const Mode& m, int N) { return ida_error(m, N, 2); }, {100, 200, 400}, 2.0);
  EXPECT_NEAR(order2, 2.0, 0.3);
}

// ---- Cantilever free vibration ----

/// L = 1, 0.05 x 0.05 section, E = 1e9, nu = 0.3, rho = 1000, clamped at
/// x = 0, P2 box mesh 20 x 2 x 2 (480 tets, 3000 free DOFs), linear,
/// undamped, released from rest at u = 0 with gravity on: it oscillates
/// about the static sag.
struct Cantilever {
  static constexpr double L = 1, b = 0.05, E = 1e9, rho = 1000;
  Model model;
  Eigen::VectorXd gravity;
  int tip_dof = -1;  // z of the vertex at (L, b/2, b/2)
  Cantilever() {
    MaterialSpec mat;
    mat.young = E;
    mat.poisson = 0.3;
    mat.density = rho;
    model = make_model(box_mesh(Vec3(L, b, b), {20, 2, 2}), 2, mat, {wall()});
    gravity = restrict_to_free(model, gravity_load(model, Vec3(0, 0, -9.81)));
    for (int k = 0; k < model.space.num_control_points(); ++k)
      if ((model.space.rest_positions[k] - Vec3(L, b / 2, b / 2)).norm() < 1e-9) tip_dof = model.dofs(k, 2);
  }
  /// Euler-Bernoulli: f1 = 1.8751^2 / (2 pi L^2) sqrt(E I / (rho A)).
  static double euler_bernoulli_f1() {
    const double A = b * b, I = b * b * b * b / 12;
    return 1.8751 * 1.8751 / (2 * kPi * L * L) * std::sqrt(E * I / (rho * A));
  }
  /// The mesh's own first frequency (inverse iteration on K^{-1} M from the
  /// gravity load, Rayleigh quotient), which the integrators should find.
  double discrete_f1() const {
    CscMatrix K, M;
    assemble_stiffness(model, K);
    assemble_mass(model, M);
    auto klu = make_klu_solver();
    klu->analyze(K);
    klu->factor(K);
    Eigen::VectorXd x = gravity, y, Ky, My;
    double lambda = 0;
    for (int it = 0; it < 30; ++it) {
      M.multiply(x, y);
      klu->solve(y);
      K.multiply(y, Ky);
      M.multiply(y, My);
      lambda = y.dot(Ky) / y.dot(My);
      x = y / y.norm();
    }
    return std::sqrt(lambda) / (2 * kPi);
  }
};

/// Frequency of z(t) from the crossings of its midrange (linear
/// interpolation between samples): consecutive crossings are half a period
/// apart.
double crossing_frequency(const std::vector<double>& t, const std::vector<double>& z) {
  const auto [lo, hi] = std::minmax_element(z.begin(), z.end());
  const double mid = 0.5 * (*lo + *hi);
  std::vector<double> crossings;
  for (std::size_t k = 1; k < z.size(); ++k) {
    const double a = z[k - 1] - mid, c = z[k] - mid;
    if ((a < 0) != (c < 0)) crossings.push_back(t[k - 1] + (t[k] - t[k - 1]) * a / (a - c));
  }
  if (crossings.size() < 3) return 0;
  return (crossings.size() - 1) / (2 * (crossings.back() - crossings.front()));
}

double cantilever_frequency(TimeIntegrator& integrator, const Cantilever& c, double end, double every,
                            double* sag) {
  std::vector<double> t{0}, z{0};
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(c.model.num_free());
  State state{0.0, zero, zero};
  integrate(integrator, state, output_times(0.0, end, every), [&](const State& s, const TimeIntegrator&) {
    if (s.t > 0) {
      t.push_back(s.t);
      z.push_back(s.u[c.tip_dof]);
    }
    return true;
  });
  *sag = *std::min_element(z.begin(), z.end());
  return crossing_frequency(t, z);
}

TEST(IntegratorOrder, CantileverFirstBendingFrequencyWithIdaAndArkode) {
  const Cantilever c;
  ASSERT_GE(c.tip_dof, 0);
  const double f_eb = Cantilever::euler_bernoulli_f1(), f_h = c.discrete_f1();
  // About 3 periods: the crossings at T/4, 3T/4, ..., 13T/4.
  const double end = 3.3 / f_eb, every = 1e-3;
  std::printf("cantilever: Euler-Bernoulli f1 = %.4f Hz, the mesh's f1 = %.4f Hz (%+.2f%%)\n", f_eb, f_h,
              100 * (f_h / f_eb - 1));
  // Tolerances sized for a frequency check: rtol 1e-4, atol 1e-7 m (1e-5 of
  // the sag), atol_velocity by default (atol * c / h, 3.3e-3 m/s). The
  // sudden start excites every mode; a velocity tolerance as small as atol
  // (well below the high modes' velocities, about 1e-5 m/s) would make both
  // integrators resolve those modes, at steps of 1e-6..1e-5 s instead of
  // 9e-4 (IDA) and 8e-3 s (ARKODE), which on the 6000 x 6000 KLU factors
  // would take minutes.
  const auto report = [&](const char* name, double f, const IntegratorSummary& st, double sag) {
    std::printf("cantilever, %-7s f1 = %.4f Hz: %+.2f%% from Euler-Bernoulli, %+.2f%% from the mesh's; lowest tip "
                "z %.3e m; %ld steps, %ld setups, %.2f s factorization, %.2f s solves\n",
                name, f, 100 * (f / f_eb - 1), 100 * (f / f_h - 1), sag, st.steps, st.linear_setups,
                st.seconds_factorization, st.seconds_solve);
    // Measured: IDA +0.31 % from Euler-Bernoulli (the mesh itself is +0.38 %)
    // and -0.07 % from the mesh's f1 (477 steps), ARKODE +0.43 % and +0.05 %
    // (49 steps); bounds 0.75 % and 0.3 %.
    EXPECT_NEAR(f / f_eb, 1.0, 0.0075);
    EXPECT_NEAR(f / f_h, 1.0, 0.003);
  };
  double sag = 0;
  {
    MechanicalSystem s(c.model, MechanicalOptions{}, c.gravity);
    IdaOptions o;
    o.rtol = 1e-4;
    o.atol = 1e-7;
    IdaIntegrator ida(s, o);
    const double f = cantilever_frequency(ida, c, end, every, &sag);
    report("IDA:", f, ida.summary(), sag);
  }
  {
    MechanicalSystem s(c.model, MechanicalOptions{}, c.gravity);
    ArkodeOptions o;
    o.rtol = 1e-4;
    o.atol = 1e-7;
    ArkodeIntegrator ark(s, o);
    const double f = cantilever_frequency(ark, c, end, every, &sag);
    report("ARKODE:", f, ark.summary(), sag);
  }
}

}  // namespace
}  // namespace bbfem
