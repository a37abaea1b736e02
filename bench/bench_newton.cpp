// Cost per Newton iteration of IDA and ARKODE with the condensed linear
// solver (the n x n effective matrix, bbfem KLU) against full2n (SUNDIALS'
// SUNLinSol_KLU on the 2n x 2n Newton matrix), on a corotational P2 box
// 1.2 x 0.3 x 0.3 of 20 x 3 x 3 cells (1,080 tets) clamped at x = 0 and
// falling under gravity from rest: each run integrates to a short end time
// from a fresh integrator, so every run pays the same symbolic analysis and
// the same first factorizations.
//
//   bench_newton --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
//
// Counters per run: ms_per_newton (wall time of the run / Newton
// iterations), linear_ms_per_newton (factorizations + solves of the linear
// solver / Newton iterations), s_per_setup, ms_per_solve (all solves, mass
// solves included, / Newton iterations), newton, setups (factorizations),
// steps; for the condensed runs fresh_factorizations (the rest are
// refactorizations with the pivot order kept) and factor_nnz (KLU's L + U).
// Arguments: (method: 0 IDA, 1 ARKODE; linear solver: 0 condensed with KLU
// (the default), 1 full2n, 2 condensed with CHOLMOD (make_cholmod_solver)).
// Environment: BENCH_NEWTON_END (end time, 0.005 by default),
// BENCH_NEWTON_ORDERING=colamd (KLU's ordering; AMD by default),
// BENCH_NEWTON_CHECK=0 (no backward-error check of the solves) or =all
// (every solve checked; by default the first after each factorization and
// every 8th): the condensed runs' check_ms_per_newton counter is what the
// checks and condition estimates cost.
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/integrators/arkode_integrator.hpp>
#include <bbfem/integrators/ida_integrator.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/mesh/tet_mesh.hpp>
#include <bbfem/util/timer.hpp>

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <string>

namespace {

using namespace bbfem;

MechanicalSystem& box() {
  static MechanicalSystem* system = [] {
    MaterialSpec m;
    m.model = MaterialSpec::Model::corotational;
    m.young = 1e6;
    m.poisson = 0.3;
    m.density = 1000;
    FixedSpec wall;
    wall.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
    Model model = make_model(box_mesh(Vec3(1.2, 0.3, 0.3), {20, 3, 3}), 2, m, {wall});
    Eigen::VectorXd g = restrict_to_free(model, gravity_load(model, Vec3(0, 0, -9.81)));
    return new MechanicalSystem(std::move(model), MechanicalOptions{}, std::move(g));
  }();
  return *system;
}

/// KLU's ordering: AMD, or COLAMD with BENCH_NEWTON_ORDERING=colamd.
KluOrdering ordering() {
  const char* o = std::getenv("BENCH_NEWTON_ORDERING");
  return o && std::string(o) == "colamd" ? KluOrdering::colamd : KluOrdering::amd;
}

/// The condensed path's solver: KLU (nullptr, the default) or CHOLMOD.
std::unique_ptr<LinearSolver> solver(bool cholmod, const LinearSolver** watch) {
  DirectSolveOptions options;
  const char* check = std::getenv("BENCH_NEWTON_CHECK");
  options.check_solves = !(check && std::string(check) == "0");
  if (check && std::string(check) == "all") options.check_every = 1;
  std::unique_ptr<LinearSolver> s;
  if (cholmod) s = make_cholmod_solver(options);
  else s = make_klu_solver(ordering(), options);
  *watch = s.get();
  return s;
}

void newton(benchmark::State& state) {
  MechanicalSystem& system = box();
  const bool ida = state.range(0) == 0, full2n = state.range(1) == 1, cholmod = state.range(1) == 2;
  const double end = std::getenv("BENCH_NEWTON_END") ? std::atof(std::getenv("BENCH_NEWTON_END")) : 0.005;
  IntegratorSummary s;
  LinearSolverStats ls;
  double seconds = 0;
  for (auto _ : state) {
    const LinearSolver* watch = nullptr;
    std::unique_ptr<TimeIntegrator> integrator;
    if (ida) {
      IdaOptions o;
      o.full2n = full2n;
      o.ordering = ordering();
      integrator = std::make_unique<IdaIntegrator>(system, o, solver(cholmod, &watch));
    } else {
      ArkodeOptions o;
      o.full2n = full2n;
      o.ordering = ordering();
      integrator = std::make_unique<ArkodeIntegrator>(system, o, solver(cholmod, &watch));
    }
    State x{0.0, Eigen::VectorXd::Zero(system.size()), Eigen::VectorXd::Zero(system.size())};
    const Timer timer;
    integrator->step_to(x, end);
    seconds = timer.seconds();
    s = integrator->summary();
    if (!full2n) ls = watch->stats();
    benchmark::DoNotOptimize(x.u.data());
  }
  const double per = 1e3 / static_cast<double>(s.newton_iterations);
  state.counters["ms_per_newton"] = seconds * per;
  state.counters["linear_ms_per_newton"] = (s.seconds_factorization + s.seconds_solve) * per;
  state.counters["s_per_setup"] = s.seconds_factorization / static_cast<double>(s.linear_setups);
  state.counters["ms_per_solve"] = 1e3 * s.seconds_solve / static_cast<double>(s.newton_iterations);
  if (!full2n) {
    state.counters["fresh_factorizations"] = ls.factorizations;
    state.counters["factor_nnz"] = static_cast<double>(ls.factor_nonzeros);
    state.counters["fallbacks"] = static_cast<double>(ls.fallbacks);
    state.counters["check_ms_per_newton"] = ls.seconds_checks * per;
    state.counters["checked_solves"] = static_cast<double>(ls.checked_solves);
  }
  state.counters["newton"] = static_cast<double>(s.newton_iterations);
  state.counters["setups"] = static_cast<double>(s.linear_setups);
  state.counters["steps"] = static_cast<double>(s.steps);
  state.SetLabel(std::string(ida ? "IDA" : "ARKODE") + (full2n ? " full2n" : cholmod ? " condensed (CHOLMOD)" : " condensed (KLU)") + ", n = " +
                 std::to_string(system.size()));
}

BENCHMARK(newton)
    ->ArgNames({"arkode", "solver"})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Args({0, 0})
    ->Args({0, 1})
    ->Args({0, 2})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
