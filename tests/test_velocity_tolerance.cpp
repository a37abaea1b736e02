// The default velocity tolerance of IDA and ARKODE (velocity_tolerance.hpp)
// and what it is for: with only rtol and atol given, the tip error of a
// cantilever switched on under gravity follows rtol, and the integrators do
// not resolve the mesh modes that the sudden load excites.
#include "sundials_fixtures.hpp"

#include <bbfem/integrators/arkode_integrator.hpp>
#include <bbfem/integrators/ida_integrator.hpp>
#include <bbfem/integrators/velocity_tolerance.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace bbfem;
using namespace bbfem::testing;

namespace {

/// The cantilever of the README's tolerance table, shorter: a P2 beam
/// 0.8 x 0.04 x 0.04 m (8 x 1 x 1 cells, 48 tets) whose inner vertex
/// planes are jittered along the beam by up to 0.2 cells, E = 5e8,
/// nu = 0.3, rho = 2000, clamped at x = 0, gravity switched on at t = 0,
/// undamped.
struct JitteredCantilever {
  static Model make() {
    TetMesh mesh = box_mesh(Vec3(0.8, 0.04, 0.04), {8, 1, 1});
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> jitter(-0.2 * 0.1, 0.2 * 0.1);
    for (Vec3& x : mesh.vertices)
      if (x.x() > 1e-9 && x.x() < 0.8 - 1e-9) x.x() += jitter(rng);
    MaterialSpec m = material(MaterialSpec::Model::corotational, 5e8);
    m.density = 2000;
    return make_model(std::move(mesh), 2, m, {wall()});
  }
  Model model = make();
  MechanicalSystem system{model, corotational_exact(), gravity(model)};
  Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.num_free());
  /// Free DOFs of the tip corner (0.8, 0.04, 0.04): a vertex control point,
  /// where the BB field equals its coefficient.
  int tip = [&] {
    for (int k = 0; k < model.space.num_control_points(); ++k)
      if ((model.space.rest_positions[k] - Vec3(0.8, 0.04, 0.04)).norm() < 1e-12) return model.dofs(k, 0);
    return -1;
  }();
};

/// The tip displacement at t = 0.005, 0.01, ..., `end`, and the steps taken.
template <typename Integrator, typename Options>
std::vector<Vec3> tip_history(JitteredCantilever& c, const Options& options, double end, long* steps) {
  Integrator integrator(c.system, options);
  State s{0.0, c.zero, c.zero};
  std::vector<Vec3> tip;
  for (int k = 1; k * 0.005 <= end + 1e-12; ++k) {
    integrator.step_to(s, k * 0.005);
    tip.push_back(s.u.segment<3>(c.tip));
  }
  *steps = integrator.summary().steps;
  return tip;
}

double max_distance(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double d = 0;
  for (std::size_t k = 0; k < a.size(); ++k) d = std::max(d, (a[k] - b[k]).norm());
  return d;
}

/// Least-squares slope of log(y) against log(x).
double log_log_slope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

/// The InputError of Integrator(system, options), or "accepted".
template <typename Integrator, typename Options>
std::string construction_error(MechanicalSystem& system, const Options& options) {
  try {
    Integrator integrator(system, options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

}  // namespace

TEST(VelocityTolerance, DefaultIsAtolTimesPWaveSpeedOverTheMeanElementSize) {
  // A box of 6 x 2 x 2 cells of 0.05 m: 144 tets of volume 0.05^3 / 6 each;
  // the regular tet of that volume has edge (6 sqrt 2 V)^(1/3) = 0.05 *
  // 2^(1/6). E = 1e6, nu = 0.3, rho = 1000: lambda + 2 mu = E (1 - nu) /
  // ((1 + nu)(1 - 2 nu)).
  const Model m = make_model(box_mesh(Vec3(0.3, 0.1, 0.1), {6, 2, 2}), 2,
                             material(MaterialSpec::Model::linear, 1e6), {wall()});
  const double c = std::sqrt(1e6 * 0.7 / (1.3 * 0.4) / 1000);
  const double h = 0.05 * std::pow(2.0, 1.0 / 6);
  EXPECT_NEAR(mesh_wave_frequency(m), c / h, 1e-12 * c / h);
  EXPECT_NEAR(default_atol_velocity(m, 1e-7), 1e-7 * c / h, 1e-19 * c / h);

  // The stiffest material sets c.
  MaterialSpec two = material(MaterialSpec::Model::linear, 1e6);
  MaterialRegion stiff;
  stiff.box = {Vec3(0.2, -1, -1), Vec3(1, 1, 1)};
  stiff.young = 4e6;
  two.regions.push_back(stiff);
  const Model m2 = make_model(box_mesh(Vec3(0.3, 0.1, 0.1), {6, 2, 2}), 2, two, {wall()});
  EXPECT_NEAR(mesh_wave_frequency(m2), 2 * c / h, 1e-12 * c / h);
}

TEST(VelocityTolerance, IntegratorsUseTheDefaultUnlessGivenOne) {
  FallingBar bar;
  IdaOptions o;
  o.atol = 1e-8;
  EXPECT_DOUBLE_EQ(IdaIntegrator(bar.system, o).options().atol_velocity, default_atol_velocity(bar.model, 1e-8));
  o.atol_velocity = 3e-5;
  EXPECT_EQ(IdaIntegrator(bar.system, o).options().atol_velocity, 3e-5);
  ArkodeOptions a;
  a.atol = 1e-8;
  EXPECT_DOUBLE_EQ(ArkodeIntegrator(bar.system, a).options().atol_velocity, default_atol_velocity(bar.model, 1e-8));
  a.atol_velocity = 3e-5;
  EXPECT_EQ(ArkodeIntegrator(bar.system, a).options().atol_velocity, 3e-5);

  // Invalid values name the option.
  for (double bad : {-1e-3, std::nan(""), HUGE_VAL}) {
    o.atol_velocity = bad;
    a.atol_velocity = bad;
    EXPECT_EQ(construction_error<IdaIntegrator>(bar.system, o).rfind("IdaOptions::atol_velocity: ", 0), 0u) << bad;
    EXPECT_EQ(construction_error<ArkodeIntegrator>(bar.system, a).rfind("ArkodeOptions::atol_velocity: ", 0), 0u)
        << bad;
  }
}

// Tip error against a reference (ARKODE at rtol 1e-8, whose own error is
// below 1 % of the smallest error measured here) over 0.05 s (a quarter of
// the first bending period), atol = 1e-3 rtol, atol_velocity by default.
// With error control per step, a method of order p whose step is set by a
// local error estimate of order q + 1 has a global error ~ tol^(p / (q + 1))
// (Hairer, Norsett and Wanner, Solving ODEs I, Sec. II.4): ARKODE's
// ESDIRK436 (p = 4, embedded q = 3) about tol^1, IDA's BDF2 (p = q = 2)
// tol^(2/3). Measured slopes: IDA 0.65 over rtol 1e-3 ... 1e-6, ARKODE 0.92
// over 1e-4 ... 1e-6 (at 1e-3 and 1e-4 ARKODE takes the same 17 steps, not
// yet in its asymptotic range). With one scalar tolerance (atol_velocity =
// atol) the integrators resolve the mesh modes the sudden load excites: at
// rtol 1e-3, 1572 steps instead of 42 (IDA), 301 instead of 17 (ARKODE).
template <typename Integrator, typename Options>
void expect_error_follows_rtol(const char* name, const std::vector<double>& rtols, double slope_lo,
                               double slope_hi) {
  JitteredCantilever c;
  ASSERT_GE(c.tip, 0);
  const double end = 0.05;
  long steps = 0;
  ArkodeOptions tight;
  tight.rtol = 1e-8;
  tight.atol = 1e-11;
  const std::vector<Vec3> ref = tip_history<ArkodeIntegrator>(c, tight, end, &steps);
  std::printf("reference (ARKODE, rtol 1e-8): %ld steps\n", steps);
  std::vector<double> errors;
  for (double rtol : rtols) {
    Options o;
    o.rtol = rtol;
    o.atol = 1e-3 * rtol;
    const double e = max_distance(tip_history<Integrator>(c, o, end, &steps), ref);
    std::printf("%s rtol %.0e: tip error %.3e, %ld steps\n", name, rtol, e, steps);
    errors.push_back(e);
  }
  const double slope = log_log_slope(rtols, errors);
  std::printf("%s: log-log slope of the tip error against rtol %.3f\n", name, slope);
  EXPECT_GT(slope, slope_lo);
  EXPECT_LT(slope, slope_hi);
  for (std::size_t i = 1; i < errors.size(); ++i) EXPECT_LT(errors[i], errors[i - 1]);

  // At rtol 1e-3, atol 1e-6: the default against atol_velocity = atol.
  Options loose;
  loose.rtol = 1e-3;
  loose.atol = 1e-6;
  long steps_default = 0;
  tip_history<Integrator>(c, loose, end, &steps_default);
  loose.atol_velocity = loose.atol;
  tip_history<Integrator>(c, loose, end, &steps);
  std::printf("%s rtol 1e-3: %ld steps, with atol_velocity = atol %ld steps\n", name, steps_default, steps);
  EXPECT_GT(steps, 10 * steps_default);
}

TEST(VelocityTolerance, IdaTipErrorFollowsRtolAsBdf2Should) {
  expect_error_follows_rtol<IdaIntegrator, IdaOptions>("IDA", {1e-3, 1e-4, 1e-5, 1e-6}, 0.55, 0.85);
}

TEST(VelocityTolerance, ArkodeTipErrorFollowsRtolInProportion) {
  expect_error_follows_rtol<ArkodeIntegrator, ArkodeOptions>("ARKODE", {1e-4, 1e-5, 1e-6}, 0.8, 1.25);
}
