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

/// A smooth start (modal amplitudes falling like 1 / omega^2): the linear
/// static shape under `scale` times the gravity load, at rest. Released
/// under gravity, the bar swings through its rest shape.
Eigen::VectorXd static_shape(const Model& model, double scale) {
  CscMatrix K;
  assemble_stiffness(model, K);
  auto klu = make_klu_solver();
  klu->analyze(K);
  klu->factor(K);
  Eigen::VectorXd u = scale * gravity(model);
  klu->solve(u);
  return u;
}

TEST(GeneralizedAlpha, ParametersFromRhoInf) {
  // rho_inf = 1: the trapezoidal rule (Chung & Hulbert Sec. 4, no
  // dissipation); rho_inf = 0: asymptotic annihilation.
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
/// a run with 16 times the finest step count; and the slopes between them.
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
  const State ref = system.is_linear() ? State{T, zero, mode.omega * mode.phi} : run(16 * steps.back());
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
  // 1.92-2.00. Corotational: tip 2 cm, where the corotated force departs
  // from the linear one by 10 times the bending force (the axial stretch of
  // the rotated elements): measured 1.92-2.00 (rho_inf = 0 at 25 steps
  // per period, an error of 14 %, is not yet asymptotic: 1.75).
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

}  // namespace
}  // namespace bbfem
