// The measurement behind `linear_solver: "auto"` (lib/linalg/solver_choice):
// one fresh factorization plus one solve, and one refactorization (KLU's
// klu_refactor on the previous pivot order, which the integrators get after
// their first factorization) plus one solve, of the effective matrix
// A = M + h^2 K (h = 1e-3 s, steel-free default material) on clamped P2
// boxes from 24 to 2,016 tets, for KLU and CHOLMOD.
//
//   bench_solver_choice --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// The argument is the tet count (6 tets per cube cell). Matrices are built
// once per mesh, outside every timed region.
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/mesh/tet_mesh.hpp>
#include <bbfem/scene/scene.hpp>

#include <benchmark/benchmark.h>

#include <Eigen/Core>

#include <array>
#include <map>
#include <memory>
#include <stdexcept>

namespace {

using namespace bbfem;

std::array<int, 3> cells_for(int tets) {
  switch (tets) {
    case 24: return {2, 2, 1};
    case 48: return {4, 2, 1};
    case 96: return {4, 2, 2};
    case 144: return {6, 2, 2};
    case 192: return {4, 4, 2};
    case 384: return {8, 4, 2};
    case 720: return {10, 4, 3};
    case 1080: return {10, 6, 3};
    case 1440: return {10, 8, 3};
    case 2016: return {14, 8, 3};
    default: throw std::invalid_argument("bench_solver_choice: no box registered for this tet count");
  }
}

struct Case {
  std::unique_ptr<MechanicalSystem> system;
  CscMatrix A;
  Eigen::VectorXd rhs;
};

const Case& case_for(int tets) {
  static std::map<int, std::unique_ptr<Case>> cases;
  auto& slot = cases[tets];
  if (!slot) {
    const std::array<int, 3> c = cells_for(tets);
    FixedSpec clamp;
    clamp.box.min = Vec3(-1e-9, -1, -1);
    clamp.box.max = Vec3(1e-9, 10, 10);
    Model model = make_model(box_mesh(Vec3(0.1 * c[0], 0.1 * c[1], 0.1 * c[2]), c), 2, MaterialSpec{}, {clamp},
                             "bench");
    slot = std::make_unique<Case>();
    const int n = model.num_free();
    slot->system = std::make_unique<MechanicalSystem>(std::move(model), MechanicalOptions{}, Eigen::VectorXd::Zero(n));
    Eigen::VectorXd f;
    CscMatrix K;
    slot->system->internal_force_and_tangent(Eigen::VectorXd::Zero(n), f, K);
    const double h = 1e-3;
    slot->system->effective_matrix(1.0, 0.0, h * h, K, slot->A);
    slot->rhs = Eigen::VectorXd::LinSpaced(n, -1.0, 1.0);
  }
  return *slot;
}

std::unique_ptr<LinearSolver> make(int kind) { return kind == 0 ? make_klu_solver() : make_cholmod_solver(); }

void counters(benchmark::State& state, const Case& c, const LinearSolver& solver) {
  state.counters["dofs"] = c.system->size();
  state.counters["factor_nnz"] = static_cast<double>(solver.stats().factor_nonzeros);
  state.SetLabel(solver.name());
}

/// A fresh numeric factorization and one solve.
void BM_FactorSolve(benchmark::State& state) {
  const Case& c = case_for(static_cast<int>(state.range(0)));
  auto solver = make(static_cast<int>(state.range(1)));
  MatrixProperties symmetric;
  symmetric.symmetric = true;
  Eigen::VectorXd b;
  for (auto _ : state) {
    state.PauseTiming();
    solver->analyze(c.A, symmetric);  // drops the numeric factor: the next factor() is fresh
    b = c.rhs;
    state.ResumeTiming();
    solver->factor(c.A);
    solver->solve(b);
    benchmark::DoNotOptimize(b.data());
  }
  counters(state, c, *solver);
}

/// The factorization an integrator pays after its first: KLU refactors on
/// the previous pivot order, CHOLMOD factors afresh on its analysis.
void BM_RefactorSolve(benchmark::State& state) {
  const Case& c = case_for(static_cast<int>(state.range(0)));
  auto solver = make(static_cast<int>(state.range(1)));
  MatrixProperties symmetric;
  symmetric.symmetric = true;
  solver->analyze(c.A, symmetric);
  solver->factor(c.A);
  Eigen::VectorXd b;
  for (auto _ : state) {
    state.PauseTiming();
    b = c.rhs;
    state.ResumeTiming();
    solver->factor(c.A);
    solver->solve(b);
    benchmark::DoNotOptimize(b.data());
  }
  counters(state, c, *solver);
}

void sizes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"tets", "solver"});
  for (int tets : {24, 48, 96, 144, 192, 384, 720, 1080, 1440, 2016})
    for (int kind : {0, 1}) b->Args({tets, kind});
  b->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_FactorSolve)->Apply(sizes);
BENCHMARK(BM_RefactorSolve)->Apply(sizes);

}  // namespace

BENCHMARK_MAIN();
