// Cost per Newton iteration of IDA and ARKODE with the condensed linear
// solver (the n x n effective matrix, a bbfem LinearSolver) against full2n (SUNDIALS'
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
// Where the time of an iteration goes, each per Newton iteration:
// setup_ms (factorizations), solve_ms (solves, mass solves included),
// elements_ms (the element loops of every residual and tangent evaluation
// with their scatter, from the system's counters), rest_ms (the remainder:
// SUNDIALS' own vector work, the condensation's products, filling the
// 2n x 2n matrix for full2n); residuals and tangents (evaluations per
// iteration), and residual_ms / tangent_ms, the element time split by the
// cost of one internal_force and one internal_force_and_tangent measured
// standalone (median of 7 calls at a bent state) times those counts.
// Benchmarks newton/METHOD/SOLVER: METHOD arkode or ida, SOLVER full2n
// (SUNLinSol_KLU on the 2n x 2n matrix) or one of kSolvers (the condensed
// path with that LinearSolver; klu is the program's default).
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

#include <algorithm>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <vector>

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

DirectSolveOptions check_options() {
  DirectSolveOptions options;
  const char* check = std::getenv("BENCH_NEWTON_CHECK");
  options.check_solves = !(check && std::string(check) == "0");
  if (check && std::string(check) == "all") options.check_every = 1;
  return options;
}

/// The condensed path's solvers, one line each; a null maker is full2n.
struct SolverEntry {
  const char* name;
  std::function<std::unique_ptr<LinearSolver>(const DirectSolveOptions&)> make;
};

const std::vector<SolverEntry>& solvers() {
  static const std::vector<SolverEntry> list = {
      {"full2n", nullptr},
      {"klu", [](const DirectSolveOptions& o) { return make_klu_solver(ordering(), o); }},
      {"cholmod", [](const DirectSolveOptions& o) { return make_cholmod_solver(o); }},
      {"pcg-jacobi", [](const DirectSolveOptions&) {
         IterativeSolveOptions o;
         o.preconditioner = Preconditioner::jacobi;
         return make_pcg_solver(o);
       }},
  };
  return list;
}

/// Seconds of one internal_force and of one internal_force_and_tangent on
/// the box at a bent state (u_z = -0.1 x^2 / L), medians of 7 calls.
struct ElementCosts {
  double force = 0, tangent = 0;
};

const ElementCosts& element_costs() {
  static const ElementCosts costs = [] {
    MechanicalSystem& system = box();
    const Model& model = system.model();
    Eigen::VectorXd bend = Eigen::VectorXd::Zero(3 * model.space.num_control_points());
    for (int i = 0; i < model.space.num_control_points(); ++i) {
      const double x = model.space.rest_positions[i].x();
      bend[3 * i + 2] = -0.1 * x * x / 1.2;
    }
    const Eigen::VectorXd u = restrict_to_free(model, bend);
    Eigen::VectorXd f;
    CscMatrix K;
    const auto median = [](const std::function<void()>& call) {
      std::vector<double> t;
      for (int k = 0; k < 7; ++k) {
        const Timer timer;
        call();
        t.push_back(timer.seconds());
      }
      std::sort(t.begin(), t.end());
      return t[t.size() / 2];
    };
    ElementCosts c;
    c.force = median([&] { system.internal_force(u, f); });
    c.tangent = median([&] { system.internal_force_and_tangent(u, f, K); });
    return c;
  }();
  return costs;
}

void newton(benchmark::State& state, bool ida, const SolverEntry* entry) {
  MechanicalSystem& system = box();
  const ElementCosts& costs = element_costs();
  const bool full2n = !entry->make;
  const double end = std::getenv("BENCH_NEWTON_END") ? std::atof(std::getenv("BENCH_NEWTON_END")) : 0.005;
  IntegratorSummary s;
  LinearSolverStats ls;
  MechanicalCounters before, after;
  double seconds = 0;
  for (auto _ : state) {
    const LinearSolver* watch = nullptr;
    std::unique_ptr<LinearSolver> solver;
    if (!full2n) {
      solver = entry->make(check_options());
      watch = solver.get();
    }
    std::unique_ptr<TimeIntegrator> integrator;
    if (ida) {
      IdaOptions o;
      o.full2n = full2n;
      o.ordering = ordering();
      integrator = std::make_unique<IdaIntegrator>(system, o, std::move(solver));
    } else {
      ArkodeOptions o;
      o.full2n = full2n;
      o.ordering = ordering();
      integrator = std::make_unique<ArkodeIntegrator>(system, o, std::move(solver));
    }
    State x{0.0, Eigen::VectorXd::Zero(system.size()), Eigen::VectorXd::Zero(system.size())};
    before = system.counters();
    const Timer timer;
    integrator->step_to(x, end);
    seconds = timer.seconds();
    after = system.counters();
    s = integrator->summary();
    if (!full2n) ls = watch->stats();
    benchmark::DoNotOptimize(x.u.data());
  }
  const double newton = static_cast<double>(s.newton_iterations);
  const double per = 1e3 / newton;
  state.counters["ms_per_newton"] = seconds * per;
  state.counters["linear_ms_per_newton"] = (s.seconds_factorization + s.seconds_solve) * per;
  state.counters["s_per_setup"] = s.seconds_factorization / static_cast<double>(s.linear_setups);
  state.counters["ms_per_solve"] = 1e3 * s.seconds_solve / newton;
  const double elements = (after.seconds_forces - before.seconds_forces) + (after.seconds_assembly - before.seconds_assembly);
  const double residuals = static_cast<double>(after.force_evaluations - before.force_evaluations);
  const double tangents = static_cast<double>(after.tangent_evaluations - before.tangent_evaluations);
  state.counters["setup_ms"] = s.seconds_factorization * per;
  state.counters["solve_ms"] = s.seconds_solve * per;
  state.counters["elements_ms"] = elements * per;
  state.counters["rest_ms"] = (seconds - s.seconds_factorization - s.seconds_solve - elements) * per;
  state.counters["residuals"] = residuals / newton;
  state.counters["tangents"] = tangents / newton;
  // force_evaluations counts the tangent evaluations too.
  state.counters["residual_ms"] = (residuals - tangents) * costs.force * per;
  state.counters["tangent_ms"] = tangents * costs.tangent * per;
  if (!full2n) {
    state.counters["fresh_factorizations"] = ls.factorizations;
    state.counters["factor_nnz"] = static_cast<double>(ls.factor_nonzeros);
    state.counters["fallbacks"] = static_cast<double>(ls.fallbacks);
    state.counters["check_ms_per_newton"] = ls.seconds_checks * per;
    state.counters["checked_solves"] = static_cast<double>(ls.checked_solves);
  }
  state.counters["newton"] = newton;
  state.counters["setups"] = static_cast<double>(s.linear_setups);
  state.counters["steps"] = static_cast<double>(s.steps);
  state.counters["dofs"] = system.size();
  state.counters["tets"] = system.model().mesh.num_tets();
  state.SetLabel(std::string(ida ? "IDA" : "ARKODE") +
                 (full2n ? std::string(" full2n") : std::string(" condensed (") + entry->name + ")") +
                 ", n = " + std::to_string(system.size()));
}

void register_all() {
  for (const bool ida : {false, true})
    for (const SolverEntry& entry : solvers())
      benchmark::RegisterBenchmark((std::string("newton/") + (ida ? "ida/" : "arkode/") + entry.name).c_str(), newton,
                                   ida, &entry)
          ->Iterations(1)
          ->Unit(benchmark::kSecond)
          ->UseRealTime();
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
