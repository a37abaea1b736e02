// Cantilever vibration: fixed-step implicit Euler and generalized-alpha, IDA
// and ARKODE side by side.
//
//   build/bin/cantilever_vibration            # 3 periods, default settings
//   build/bin/cantilever_vibration 1e-6       # IDA/ARKODE at rtol 1e-6
//
// A steel-stiff beam (L = 1, 0.05 x 0.05 section, E = 1e9, nu = 0.3,
// rho = 1000, P2 box mesh 20 x 2 x 2) is clamped at x = 0 and released from
// rest under gravity, so it oscillates about its static sag. Euler-Bernoulli
// theory gives the first bending frequency
//   f1 = 1.8751^2 / (2 pi L^2) sqrt(E I / (rho A)) = 8.08 Hz.
// Each integrator runs the same MechanicalSystem (linear material, no
// damping); the program measures the frequency of the tip's vertical motion
// from its zero crossings about the mean, the amplitude decay from the first
// to the last period (undamped, so any decay is the integrator's numerical
// damping: backward Euler damps strongly, BDF2 and the L-stable ESDIRK a
// little at this accuracy, generalized-alpha at the same fixed step as
// implicit Euler not at all at this mode), and the run time. Exits 0 when every frequency
// and decay is where the README's table puts it (the bounds beside each
// integrator below; they are for the default rtol 1e-4).
#include <bbfem/integrators/make_integrator.hpp>
#include <bbfem/fem/probe.hpp>
#include <bbfem/util/timer.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>

using namespace bbfem;

namespace {

struct Measured {
  double frequency = 0, decay = 0, seconds = 0;
  long steps = 0;
};

Measured measure(const Model& model, const Eigen::VectorXd& f_ext, const IntegratorOptions& options, double end) {
  MechanicalSystem system(model, MechanicalOptions{}, f_ext);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.num_free());
  Timer timer;
  auto integrator = make_integrator(options, system);
  const ProbeLocation tip = *locate_point(model.mesh, Vec3(1, 0.025, 0.025));
  State state{0.0, zero, zero};
  std::vector<double> t, z;
  const int samples = 1200;
  for (int k = 1; k <= samples; ++k) {
    const double tk = end * k / samples;
    integrator->step_to(state, tk);
    t.push_back(tk);
    z.push_back(evaluate_field(model, tip, expand_from_free(model, state.u)).z());
  }
  Measured m;
  m.seconds = timer.seconds();
  m.steps = integrator->summary().steps;
  double mean = 0;
  for (double x : z) mean += x / z.size();
  // Upward zero crossings of z - mean, linearly interpolated.
  std::vector<double> crossings;
  for (std::size_t k = 1; k < z.size(); ++k)
    if (z[k - 1] < mean && z[k] >= mean)
      crossings.push_back(t[k - 1] + (mean - z[k - 1]) / (z[k] - z[k - 1]) * (t[k] - t[k - 1]));
  if (crossings.size() >= 2)
    m.frequency = (crossings.size() - 1) / (crossings.back() - crossings.front());
  // Peak-to-peak amplitude over the first and the last full period.
  auto amplitude = [&](double from, double to) {
    double lo = 1e300, hi = -1e300;
    for (std::size_t k = 0; k < t.size(); ++k)
      if (t[k] >= from && t[k] <= to) lo = std::min(lo, z[k]), hi = std::max(hi, z[k]);
    return hi - lo;
  };
  if (crossings.size() >= 3)
    m.decay = amplitude(crossings[crossings.size() - 2], crossings.back()) / amplitude(crossings[0], crossings[1]);
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  const double rtol = argc > 1 ? std::atof(argv[1]) : 1e-4;
  const double L = 1, b = 0.05, E = 1e9, nu = 0.3, rho = 1000;
  MaterialSpec steel_like;
  steel_like.young = E;
  steel_like.poisson = nu;
  steel_like.density = rho;
  FixedSpec clamp;
  clamp.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
  const Model model = make_model(box_mesh(Vec3(L, b, b), {20, 2, 2}), 2, steel_like, {clamp});
  const Eigen::VectorXd f_ext = restrict_to_free(model, gravity_load(model, Vec3(0, 0, -9.81)));

  const double I = b * b * b * b / 12, A = b * b;
  const double f1 = 1.8751 * 1.8751 / (2 * M_PI * L * L) * std::sqrt(E * I / (rho * A));
  const double end = 3.5 / f1;

  ImplicitEulerOptions euler;
  euler.dt = 1 / (f1 * 200);  // 200 steps per period
  GeneralizedAlphaOptions alpha;  // rho_inf 0.9, the default
  alpha.dt = euler.dt;
  IdaOptions ida;
  ida.rtol = rtol;
  // The tip moves ~1e-2 m: atol 1e-3 rtol metres is 1e-5 of that at the
  // default rtol. atol_velocity stays at its default, atol * c / h (see
  // velocity_tolerance.hpp): one tolerance of 1e-5 for u and v measured
  // 1403 IDA steps and 432 ARKODE steps here, 4.8 s and 10.3 s.
  ida.atol = rtol * 1e-3;
  ArkodeOptions arkode;
  arkode.rtol = ida.rtol;
  arkode.atol = ida.atol;

  std::printf("Euler-Bernoulli f1 = %.4f Hz; 3.5 periods; IDA/ARKODE rtol %g\n", f1, rtol);
  std::printf("%-22s %10s %8s %14s %9s %8s\n", "integrator", "f [Hz]", "error", "amplitude decay", "time [s]", "steps");
  // Bounds: |frequency error| and the amplitude decay's range. Measured (rtol
  // 1e-4): implicit Euler +0.45 %, decay 0.9058; generalized-alpha (rho_inf
  // 0.9) +0.07 %, 0.9989; IDA +0.23 %, 1.0001 (489 steps); ARKODE +0.35 %,
  // 0.9936 (62 steps: 18 per period, where the L-stable ESDIRK damps a
  // little). Bounds: 0.75 % for implicit Euler, 0.5 % for generalized-alpha,
  // IDA and ARKODE; decay in [0.895, 0.915] for implicit Euler (its numerical
  // damping), [0.99, 1.005] for ARKODE, [0.995, 1.005] for the others.
  struct Case {
    const char* name;
    IntegratorOptions spec;
    double max_error, min_decay, max_decay;
  };
  bool ok = true;
  for (const Case& c : {Case{"implicit Euler h=T/200", euler, 0.0075, 0.895, 0.915},
                        Case{"gen.-alpha h=T/200", alpha, 0.005, 0.995, 1.005},
                        Case{"IDA (BDF, order <= 2)", ida, 0.005, 0.995, 1.005},
                        Case{"ARKODE ESDIRK436L2SA", arkode, 0.005, 0.99, 1.005}}) {
    const Measured m = measure(model, f_ext, c.spec, end);
    const double err = (m.frequency - f1) / f1;
    std::printf("%-22s %10.4f %+7.2f%% %14.4f %9.2f %8ld\n", c.name, m.frequency, 100 * err, m.decay, m.seconds,
                m.steps);
    const bool within = std::abs(err) < c.max_error && m.decay >= c.min_decay && m.decay <= c.max_decay;
    if (!within)
      std::printf("  outside the bounds: |error| < %.2f %%, decay in [%.3f, %.3f]\n", 100 * c.max_error, c.min_decay,
                  c.max_decay);
    ok = ok && within;
  }
  return ok ? 0 : 1;
}
