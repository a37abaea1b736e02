// Generalized-alpha (integrators/generalized_alpha.hpp) against Chung &
// Hulbert 1993: its parameters from rho_inf, second order (linear and
// corotational), the spectral radius of its amplification at high and low
// frequency, energy and momentum conservation at rho_inf = 1, the
// cantilever's amplitude against implicit Euler's numerical damping, and
// the integrator interface (continuation, restart, the acceleration as
// private state, step cutting).
#include "sundials_fixtures.hpp"
#include <bbfem/integrators/make_integrator.hpp>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>
#include <vector>

namespace bbfem {
namespace {

using testing::gravity;
using testing::material;
using testing::wall;

const double kPi = 3.14159265358979323846;

static_assert(!std::is_constructible_v<GeneralizedAlpha, MechanicalSystem&&, const GeneralizedAlphaOptions&>);
static_assert(std::is_constructible_v<GeneralizedAlpha, MechanicalSystem&, const GeneralizedAlphaOptions&>);

GeneralizedAlphaOptions options(double dt, double rho_inf, double tol = 1e-10) {
  GeneralizedAlphaOptions o;
  o.dt = dt;
  o.rho_inf = rho_inf;
  o.tol = tol;
  return o;
}

/// A P2 bar 1 x 0.2 x 0.2 (4 x 1 x 1 cells) clamped at x = 0, E = 1e6.
Model bar(MaterialSpec::Model kind) {
  return make_model(box_mesh(Vec3(1, 0.2, 0.2), {4, 1, 1}), 2, material(kind, 1e6), {wall()});
}

TEST(GeneralizedAlpha, ParametersFromRhoInf) {
  // rho_inf = 1: Newmark's average acceleration (gamma = 1/2, beta = 1/4,
  // no dissipation); rho_inf = 0: asymptotic annihilation (Chung & Hulbert
  // 1993).
  const auto one = GeneralizedAlphaParameters::from_rho_inf(1);
  EXPECT_DOUBLE_EQ(one.alpha_m, 0.5);
  EXPECT_DOUBLE_EQ(one.alpha_f, 0.5);
  EXPECT_DOUBLE_EQ(one.gamma, 0.5);
  EXPECT_DOUBLE_EQ(one.beta, 0.25);
  const auto zero = GeneralizedAlphaParameters::from_rho_inf(0);
  EXPECT_DOUBLE_EQ(zero.alpha_m, -1);
  EXPECT_DOUBLE_EQ(zero.alpha_f, 0);
  EXPECT_DOUBLE_EQ(zero.gamma, 1.5);
  EXPECT_DOUBLE_EQ(zero.beta, 1);
  const auto p = GeneralizedAlphaParameters::from_rho_inf(0.5);
  EXPECT_DOUBLE_EQ(p.alpha_m, 0);
  EXPECT_DOUBLE_EQ(p.alpha_f, 1.0 / 3);
  EXPECT_DOUBLE_EQ(p.gamma, 0.5 + 1.0 / 3);  // second order: gamma = 1/2 - alpha_m + alpha_f

  const Model m = bar(MaterialSpec::Model::linear);
  MechanicalSystem system(m, MechanicalOptions{}, gravity(m));
  for (double bad : {-0.1, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
    try {
      make_integrator(options(1e-3, bad), system);
      ADD_FAILURE() << "rho_inf " << bad << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("rho_inf must be in [0, 1]"), std::string::npos) << e.what();
      EXPECT_EQ(e.key(), "rho_inf");
    }
  }
  GeneralizedAlphaOptions o;
  o.dt = 0;
  EXPECT_THROW(make_integrator(o, system), InputError);
  o = GeneralizedAlphaOptions{};
  o.tol = 0;
  EXPECT_THROW(make_integrator(o, system), InputError);
  State wrong{0.0, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)};
  EXPECT_THROW(make_integrator(GeneralizedAlphaOptions{}, system)->step_to(wrong, 1e-3), InputError);
}

/// The lowest free vibration mode of a model's rest stiffness: K phi =
/// omega^2 M phi, phi scaled to a tip amplitude (largest entry) `tip`.
struct LowestMode {
  Eigen::VectorXd phi;
  double omega = 0;
  LowestMode(const Model& model, double tip) {
    CscMatrix K, M;
    assemble_stiffness(model, K);
    assemble_mass(model, M);
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(K.to_dense(), M.to_dense());
    omega = std::sqrt(eig.eigenvalues()[0]);
    phi = eig.eigenvectors().col(0);
    phi *= tip / phi.cwiseAbs().maxCoeff();
  }
  double period() const { return 2 * kPi / omega; }
};

/// Started in the rest shape with the velocity of the lowest mode, omega
/// phi (tip amplitude `tip`, no load), for one period of that mode in N
/// steps for each N of `steps`: the displacement errors |u - u_ref| / |phi|
/// (at t = T, where u = 0, they measure the phase error to first order),
/// against the exact phi sin(omega t) for a linear material, else against
/// a run with 8 times the finest step count; and the slopes between them.
///
/// For the corotational material the nonlinearity feeds the bar's axial
/// and shear modes (up to 1e3 times omega), which no step here resolves:
/// the velocity error carries them and levels off (measured 4e-4 of
/// omega |phi| from 200 to 400 steps), while the displacement error, where
/// they enter divided by their frequency, falls as h^2. A start from the
/// displaced mode would be worse: the bent shape with the lengths of the
/// linear mode stretches the stiff axial fibres to second order (60 times
/// the bending force at a 5 cm tip) and rings them from the first step.
std::vector<double> measured_orders(const Model& model, const MechanicalOptions& mo, double tip, double rho_inf,
                                    const std::vector<int>& steps, const char* name) {
  MechanicalSystem system(model, mo, Eigen::VectorXd::Zero(model.num_free()));
  const LowestMode mode(model, tip);
  const double T = mode.period();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(mode.phi.size());
  const auto run = [&](int N) {
    GeneralizedAlpha ga(system, options(T / N, rho_inf, 1e-12));
    State s{0.0, zero, mode.omega * mode.phi};
    ga.step_to(s, T);
    EXPECT_EQ(ga.summary().steps, N);
    EXPECT_EQ(ga.summary().step_cuts, 0);
    return s;
  };
  const State ref = system.is_linear() ? State{T, zero, mode.omega * mode.phi} : run(8 * steps.back());
  std::vector<double> errors, orders;
  for (int N : steps) {
    const State s = run(N);
    errors.push_back((s.u - ref.u).norm() / mode.phi.norm());
  }
  std::printf("%-18s rho_inf %.2f (T = %.3f s) errors", name, rho_inf, T);
  for (double e : errors) std::printf(" %.3e", e);
  for (std::size_t k = 1; k < errors.size(); ++k)
    orders.push_back(std::log(errors[k - 1] / errors[k]) / std::log(double(steps[k]) / steps[k - 1]));
  std::printf("  orders");
  for (double o : orders) std::printf(" %.3f", o);
  std::printf("\n");
  return orders;
}

TEST(GeneralizedAlpha, IsSecondOrderOnALinearAndACorotationalBar) {
  // Linear: the mode alone, against the closed form (tip 1 cm): measured
  // 1.92-2.00. Corotational: tip 2 cm, where the corotated force at the
  // mode's shape departs from the linear one by 24 times the bending force
  // (the axial stretch of the rotated elements): measured 1.92-2.01
  // (rho_inf = 0 at 25 steps per period, an error of 14 %, is not yet
  // asymptotic: 1.75).
  const Model lin = bar(MaterialSpec::Model::linear);
  const Model corot = bar(MaterialSpec::Model::corotational);
  for (double rho : {1.0, 0.9, 0.5, 0.0}) {
    for (double o : measured_orders(lin, MechanicalOptions{}, 0.01, rho, {50, 100, 200, 400}, "linear bar"))
      EXPECT_NEAR(o, 2.0, 0.1) << rho;
    if (rho == 0.9) continue;  // as 1.0 to three digits: spare the time
    for (double o : measured_orders(corot, testing::corotational_exact(), 0.02, rho, {50, 100, 200},
                                    "corotational bar"))
      EXPECT_NEAR(o, 2.0, 0.1) << rho;
  }
}

/// The one-step amplification matrix of the scheme on the mode phi of a
/// linear, unloaded system, in the modal coordinates (q, q', q''): the
/// step keeps the modes apart (its update is a rational function of
/// M^{-1} K), so a state in the mode stays there. One step from each of
/// three modal states S (u, v and the acceleration, set as the private
/// state) gives the columns of A S. (Not the unit states: from (0, 0, 1)
/// at rho_inf = 1 Newton's start is already the answer, and a residual at
/// round-off cannot be reduced by the relative test.)
Eigen::Matrix3d amplification(MechanicalSystem& system, const Eigen::VectorXd& phi, double dt, double rho_inf) {
  GeneralizedAlpha ga(system, options(dt, rho_inf));
  Eigen::VectorXd Mphi;
  system.mass().multiply(phi, Mphi);
  const double mm = phi.dot(Mphi);
  Eigen::Matrix3d S, AS;
  S << 1, 0, 1,  //
      0, 1, 1,   //
      0, 0, 1;
  for (int j = 0; j < 3; ++j) {
    State s{0.0, S(0, j) * phi, S(1, j) * phi};
    ga.restore_private_state(S(2, j) * phi);
    ga.step_to(s, dt);
    const Eigen::VectorXd a = ga.private_state();
    AS.col(j) << s.u.dot(Mphi) / mm, s.v.dot(Mphi) / mm, a.dot(Mphi) / mm;
    // One step, still in the mode (to round-off of the mode's own scale).
    EXPECT_EQ(ga.summary().steps, j + 1);
    EXPECT_LT((s.u - AS(0, j) * phi).norm(), 1e-9 * phi.norm() * AS.col(j).cwiseAbs().maxCoeff());
  }
  return AS * S.inverse();
}

double spectral_radius(const Eigen::Matrix3d& A) { return Eigen::EigenSolver<Eigen::Matrix3d>(A).eigenvalues().cwiseAbs().maxCoeff(); }

TEST(GeneralizedAlpha, DampsTheHighestModeByRhoInfAndKeepsTheLowest) {
  // Chung & Hulbert's design: the spectral radius of the amplification is
  // rho_inf as omega h -> infinity and 1 - O((omega h)^3) as omega h -> 0.
  // The bar's lowest mode at 100 steps per period (omega h = 0.063), its
  // highest at omega h = 1e4; and, for the record, the highest at the
  // lowest's step (omega h = 23.6), where the radius is still above rho_inf.
  const Model lin = bar(MaterialSpec::Model::linear);
  MechanicalSystem system(lin, MechanicalOptions{}, Eigen::VectorXd::Zero(lin.num_free()));
  CscMatrix K, M;
  assemble_stiffness(lin, K);
  assemble_mass(lin, M);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(K.to_dense(), M.to_dense());
  const int n = lin.num_free();
  const double w_low = std::sqrt(eig.eigenvalues()[0]), w_high = std::sqrt(eig.eigenvalues()[n - 1]);
  const Eigen::VectorXd low = eig.eigenvectors().col(0), high = eig.eigenvectors().col(n - 1);
  const double dt = 2 * kPi / w_low / 100;
  for (double rho : {1.0, 0.9, 0.5, 0.0}) {
    const double r_low = spectral_radius(amplification(system, low, dt, rho));
    const double r_high = spectral_radius(amplification(system, high, 1e4 / w_high, rho));
    const double r_between = spectral_radius(amplification(system, high, dt, rho));
    std::printf("rho_inf %.2f: spectral radius at omega h = 0.063: 1 - %.3e; 1e4: %.5f; %.1f: %.5f\n", rho, 1 - r_low,
                r_high, w_high * dt, r_between);
    // Measured: 1 - 1.6e-15, 1 - 1.1e-9, 1 - 2.9e-7, 1 - 7.7e-6 at the low
    // end; 1.00000, 0.90145, 0.50168, 0.00216 at the high end.
    EXPECT_NEAR(r_high, rho, 0.005) << rho;
    EXPECT_LE(r_low, 1 + 1e-12) << rho;
    EXPECT_GE(r_low, 1 - 1e-5) << rho;
    if (rho == 1.0) {  // no dissipation at any frequency
      EXPECT_NEAR(r_low, 1.0, 1e-12);
      // The spurious root is -1 and the principal pair near it at large
      // omega h: the eigenvalues of a nearly defective matrix, to about
      // the square root of round-off (measured 1 + 4e-9).
      EXPECT_NEAR(r_between, 1.0, 1e-7);
    } else {
      EXPECT_LT(r_between, 1 - 0.03) << rho;
    }
  }
}

/// kinetic + elastic - f_ext.u + dissipated: constant along the exact motion.
double balance(MechanicalSystem& s, const State& state, double dissipated) {
  return s.kinetic_energy(state.v) + s.elastic_energy(state.u) - s.external_force().dot(state.u) + dissipated;
}

TEST(GeneralizedAlpha, ConservesTheEnergyOfALinearSystemWithRhoInfOne) {
  // The bar released from rest under gravity (every mode excited), 1000
  // steps of 0.01 s (about 100 per period of the lowest mode), with and
  // without Rayleigh damping: at rho_inf = 1 the scheme is the implicit
  // midpoint rule, whose discrete energy balance is exact for a linear
  // force, and the dissipation booked per step is exactly what it takes
  // out; so kinetic + elastic - f_ext.u + dissipated stays at its start to
  // round-off. rho_inf = 0.9 dissipates the high modes.
  const Model lin = bar(MaterialSpec::Model::linear);
  for (double damping : {0.0, 0.5}) {
    MechanicalOptions mo;
    mo.damping_mass = damping;
    mo.damping_stiffness = damping * 1e-3;
    MechanicalSystem system(lin, mo, gravity(lin));
    for (double rho : {1.0, 0.9}) {
      GeneralizedAlpha ga(system, options(0.01, rho));
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(lin.num_free());
      State s{0.0, zero, zero};
      double scale = 0, drift = 0, lowest = 0;
      integrate(ga, s, output_times(0, 10, 0.01), [&](const State& state, const TimeIntegrator& i) {
        scale = std::max(scale, system.kinetic_energy(state.v) + system.elastic_energy(state.u));
        const double b = balance(system, state, i.dissipated());
        drift = std::max(drift, std::abs(b));
        lowest = std::min(lowest, b);
        return true;
      });
      std::printf("damping %.1f rho_inf %.1f: largest |balance| %.3e of energy %.3e (lowest %.3e), dissipated %.3e\n",
                  damping, rho, drift, scale, lowest, ga.dissipated());
      EXPECT_EQ(ga.summary().steps, 1000);
      if (damping > 0) {
        EXPECT_GT(ga.dissipated(), 0.2 * scale);  // measured 0.28
      }
      // Measured at rho_inf = 1: 4.1e-13 and 2.8e-13 of the energy.
      if (rho == 1.0) EXPECT_LT(drift, 1e-11 * scale) << damping;
      // rho_inf = 0.9, undamped: the numerical dissipation (not booked)
      // takes 4.1e-5 of the energy, all from the high modes. Damped: the
      // midpoint rule books the damping to second order (7e-5 off).
      else if (damping == 0) EXPECT_LT(lowest, -1e-5 * scale);
      else EXPECT_LT(drift, 2e-4 * scale);
    }
  }
}

TEST(GeneralizedAlpha, ConservesTheMomentaOfASpinningBodyWithRhoInfOne) {
  // A free corotational bar (1 x 0.1 x 0.1, E = 1e7) spun at 1 turn/s about
  // z, no load: the consistent force carries no net force or torque, and
  // the implicit midpoint rule (rho_inf = 1) keeps the quadratic invariants
  // p = sum M v and L = sum M x x v to Newton's tolerance.
  MaterialSpec mat = material(MaterialSpec::Model::corotational, 1e7);
  const Model free_bar = make_model(box_mesh(Vec3(1, 0.1, 0.1), {6, 1, 1}), 2, mat, {});
  MechanicalSystem system(free_bar, testing::corotational_exact(), Eigen::VectorXd::Zero(free_bar.num_free()));
  Eigen::VectorXd v(free_bar.num_free());
  for (int k = 0; k < free_bar.space.num_control_points(); ++k)
    v.segment<3>(3 * k) = Vec3(0, 0, 2 * kPi).cross(free_bar.space.rest_positions[k] - Vec3(0.5, 0.05, 0.05));
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(v.size());
  const auto L0 = system.momentum(zero, v);
  for (double rho : {1.0, 0.9}) {
    GeneralizedAlpha ga(system, options(0.01, rho, 1e-12));
    State s{0.0, zero, v};
    ga.step_to(s, 0.5);  // half a turn
    const auto L = system.momentum(s.u, s.v);
    const double dL = (L.angular - L0.angular).norm() / L0.angular.norm();
    std::printf("rho_inf %.1f: |dL| / |L| = %.3e, |p| = %.3e, %ld Newton iterations in %ld steps\n", rho, dL,
                L.linear.norm(), ga.summary().newton_iterations, ga.summary().steps);
    EXPECT_LT(L.linear.norm(), 1e-9 * L0.angular.norm());
    // Measured: 2.6e-15 at rho_inf = 1; 1.4e-4 at 0.9, whose
    // dissipation of the high modes takes angular momentum with it.
    if (rho == 1.0) {
      EXPECT_LT(dL, 1e-10);
    }
  }
}

/// Tip z of the cantilever of the README's integrator comparison (L = 1,
/// 0.05 x 0.05, E = 1e9, rho = 1000, linear, undamped, released from rest
/// under gravity) on a P2 10 x 1 x 1 mesh, every step of T/200 for 3.5
/// periods, and its amplitude decay: the last full period's swing over the
/// first's (between the upward crossings of the mean at about 0.75, 1.75 and
/// 2.75 periods: one period apart).
double cantilever_decay(const IntegratorOptions& o, double T, double* frequency) {
  MaterialSpec mat = material(MaterialSpec::Model::linear, 1e9);
  const Model model = make_model(box_mesh(Vec3(1, 0.05, 0.05), {10, 1, 1}), 2, mat, {wall()});
  int tip = -1;
  for (int k = 0; k < model.space.num_control_points(); ++k)
    if ((model.space.rest_positions[k] - Vec3(1, 0.05, 0.05)).norm() < 1e-9) tip = model.dofs(k, 2);
  EXPECT_GE(tip, 0);
  MechanicalSystem system(model, MechanicalOptions{}, gravity(model));
  auto integrator = make_integrator(o, system);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.num_free());
  State s{0.0, zero, zero};
  std::vector<double> t{0}, z{0};
  integrate(*integrator, s, output_times(0, 3.5 * T, T / 200), [&](const State& state, const TimeIntegrator&) {
    if (state.t > 0) t.push_back(state.t), z.push_back(state.u[tip]);
    return true;
  });
  double mean = 0;
  for (double x : z) mean += x / z.size();
  std::vector<double> up;  // upward crossings of the mean
  for (std::size_t k = 1; k < z.size(); ++k)
    if (z[k - 1] < mean && z[k] >= mean) up.push_back(t[k - 1] + (mean - z[k - 1]) / (z[k] - z[k - 1]) * (t[k] - t[k - 1]));
  EXPECT_GE(up.size(), 3u);
  if (up.size() < 3) return 0;
  *frequency = (up.size() - 1) / (up.back() - up.front());
  const auto swing = [&](double from, double to) {
    double lo = 1e300, hi = -1e300;
    for (std::size_t k = 0; k < t.size(); ++k)
      if (t[k] >= from && t[k] <= to) lo = std::min(lo, z[k]), hi = std::max(hi, z[k]);
    return hi - lo;
  };
  return swing(up[up.size() - 2], up.back()) / swing(up[0], up[1]);
}

TEST(GeneralizedAlpha, KeepsTheCantileverAmplitudeThatImplicitEulerLoses) {
  // Euler-Bernoulli: f1 = 1.8751^2 / (2 pi L^2) sqrt(E I / (rho A)).
  const double f_eb = 1.8751 * 1.8751 / (2 * kPi) * std::sqrt(1e9 * std::pow(0.05, 4) / 12 / (1000 * 0.05 * 0.05));
  const double T = 1 / f_eb;
  ImplicitEulerOptions euler;
  euler.dt = T / 200;
  double f_euler = 0, f_ga = 0, f_ga9 = 0;
  const double d_euler = cantilever_decay(euler, T, &f_euler);
  const double d_ga = cantilever_decay(options(T / 200, 1.0, 1e-8), T, &f_ga);
  const double d_ga9 = cantilever_decay(options(T / 200, 0.9, 1e-8), T, &f_ga9);
  std::printf("amplitude decay per period at T/200: implicit Euler %.4f (f %.3f Hz), generalized-alpha "
              "rho_inf 1: %.4f (%.3f Hz), 0.9: %.4f (%.3f Hz); Euler-Bernoulli %.3f Hz\n",
              d_euler, f_euler, d_ga, f_ga, d_ga9, f_ga9, f_eb);
  // Implicit Euler's numerical damping: (1 + (omega h)^2)^(-N/2) per period
  // of N steps, 0.906 at N = 200 (measured 0.905, as on the README's
  // 20 x 2 x 2 mesh). Generalized-alpha loses 1.4e-8 per period at rho_inf =
  // 0.9 and nothing at 1 (measured 1.0009 and 1.0007: the higher modes in the
  // swing).
  EXPECT_LT(d_euler, 0.93);
  EXPECT_NEAR(d_ga, 1.0, 0.005);
  EXPECT_NEAR(d_ga9, 1.0, 0.005);
  EXPECT_NEAR(f_ga / f_eb, 1.0, 0.02);  // the coarse mesh's own frequency is above f_eb
}

/// The cantilever of the interface tests: corotational P2 bar 1 x 0.2 x 0.2,
/// E = 1e6, under gravity, released from rest (sag 0.4 L: large rotations).
struct Falling {
  Model model = bar(MaterialSpec::Model::corotational);
  MechanicalSystem system{model, testing::corotational_exact(), gravity(model)};
  Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.num_free());
};

TEST(GeneralizedAlpha, ContinuesFromItsOwnStateAndRestartsFromAnyOther) {
  Falling c;
  const GeneralizedAlphaOptions o = options(0.01, 0.9);
  auto once = make_integrator(o, c.system);
  State a{0.0, c.zero, c.zero};
  once->step_to(a, 0.2);
  auto twice = make_integrator(o, c.system);
  State b{0.0, c.zero, c.zero};
  twice->step_to(b, 0.083);  // not a multiple of dt: reached by the first step past it
  EXPECT_NEAR(b.t, 0.09, 1e-15);
  twice->step_to(b, 0.2);
  EXPECT_EQ(twice->summary().restarts, 0);
  EXPECT_EQ(twice->summary().steps, 20);
  EXPECT_EQ(twice->summary().last_order, 2);
  EXPECT_EQ((a.u - b.u).norm(), 0.0);  // the steps do not depend on the output times
  EXPECT_EQ((a.v - b.v).norm(), 0.0);
  // A changed state is a new initial value problem: its acceleration comes
  // from the equations of motion again.
  State changed = b;
  changed.v.setZero();
  twice->step_to(changed, 0.3);
  EXPECT_EQ(twice->summary().restarts, 1);
  auto fresh = make_integrator(o, c.system);
  State reference = b;
  reference.v.setZero();
  fresh->step_to(reference, 0.3);
  EXPECT_LT((changed.u - reference.u).norm(), 1e-12 * reference.u.norm());
}

TEST(GeneralizedAlpha, ReportsTheResidualOfItsLastBalance) {
  Falling c;
  GeneralizedAlpha ga(c.system, options(0.01, 0.9, 1e-10));
  EXPECT_TRUE(std::isnan(ga.residual_norm()));  // no step yet
  State s{0.0, c.zero, c.zero};
  ga.step_to(s, 0.05);
  // Newton's final ||g|| at the accepted a_{n+1}, evaluated afresh.
  const std::vector<double>& g = ga.stats().last_residuals;
  ASSERT_GE(g.size(), 2u);
  const double r = ga.residual_norm();
  std::printf("residual_norm %.3e N, Newton's last %.3e of its first %.3e\n", r, g.back(), g.front());
  EXPECT_NEAR(r, g.back(), 1e-6 * g.back() + 1e-14 * g.front());
  EXPECT_LE(r, 1e-10 * g.front() * (1 + 1e-6));
}

TEST(GeneralizedAlpha, ThePrivateStateGivesABitwiseContinuation) {
  Falling c;
  const GeneralizedAlphaOptions o = options(0.01, 0.9);
  GeneralizedAlpha whole(c.system, o);
  State a{0.0, c.zero, c.zero};
  whole.step_to(a, 0.1);
  const State checkpoint = a;
  const Eigen::VectorXd acceleration = whole.private_state();
  ASSERT_EQ(acceleration.size(), c.zero.size());
  whole.step_to(a, 0.2);
  // Resumed in a new integrator from the checkpoint and its private state.
  GeneralizedAlpha resumed(c.system, o);
  resumed.restore_private_state(acceleration);
  State b = checkpoint;
  resumed.step_to(b, 0.2);
  EXPECT_EQ(resumed.summary().restarts, 0);
  EXPECT_EQ((a.u - b.u).norm(), 0.0);
  EXPECT_EQ((a.v - b.v).norm(), 0.0);
  EXPECT_EQ((whole.private_state() - resumed.private_state()).norm(), 0.0);
  // Without it the integrator restarts with the acceleration of the
  // equations of motion at the checkpoint, which is not the scheme's a_n.
  GeneralizedAlpha restarted(c.system, o);
  State r = checkpoint;
  restarted.step_to(r, 0.2);
  std::printf("restart without the acceleration: |u - u_continued| = %.3e of |u| %.3e\n", (r.u - a.u).norm(),
              a.u.norm());
  EXPECT_GT((r.u - a.u).norm(), 1e-9 * a.u.norm());
  EXPECT_THROW(resumed.restore_private_state(Eigen::VectorXd::Zero(3)), InputError);
}

TEST(GeneralizedAlpha, CutsAStepWhoseNewtonFails) {
  // The falling bar at dt = 0.05 with 3 Newton iterations allowed: the
  // first steps (the sudden load, large rotations) need more and are
  // retried as halves (fixed_step.hpp), the acceleration restored with u
  // and v; output times stay nominal. The cut run is as accurate as the
  // uncut one (20 iterations) against a run at dt / 8.
  Falling c;
  const auto run = [&](double dt, int iterations, IntegratorSummary* summary) {
    GeneralizedAlphaOptions o = options(dt, 0.9, 1e-8);
    o.max_iterations = iterations;
    GeneralizedAlpha ga(c.system, o);
    State s{0.0, c.zero, c.zero};
    ga.step_to(s, 0.2);
    EXPECT_NEAR(s.t, 0.2, 1e-15);
    if (summary) *summary = ga.summary();
    return s.u;
  };
  IntegratorSummary cut, uncut;
  const Eigen::VectorXd u_cut = run(0.05, 3, &cut), u_uncut = run(0.05, 20, &uncut), ref = run(0.05 / 8, 20, nullptr);
  const double e_cut = (u_cut - ref).norm(), e_uncut = (u_uncut - ref).norm();
  std::printf("step cuts %ld (%ld steps): error %.3e; uncut (%ld steps, %.1f iterations per step): %.3e\n",
              cut.step_cuts, cut.steps, e_cut, uncut.steps, double(uncut.newton_iterations) / uncut.steps, e_uncut);
  EXPECT_EQ(uncut.step_cuts, 0);
  EXPECT_GT(cut.step_cuts, 0);  // measured: 3
  EXPECT_EQ(cut.steps, 4 + cut.step_cuts);
  EXPECT_GT(cut.convergence_failures, 0);
  EXPECT_LE(e_cut, e_uncut);
}

}  // namespace
}  // namespace bbfem
