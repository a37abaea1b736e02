// Benchmarks of the element matrices, the global assembly and the matrix
// pattern on a ~50k-tet P2 box, and of KLU (analyse, fresh factorization,
// refactorization with the previous pivot order, solve) on ~1k- and ~4k-tet
// P2 boxes clamped on their x = 0 face, for both of KLU's fill-reducing
// orderings (AMD, COLAMD).
//
//   bench_assembly --benchmark_filter='Element|Assemble|Pattern'
//   bench_assembly --benchmark_filter='Klu.*tets:1080'
//
// KLU benchmarks take the argument pair (tets, ordering) with ordering 0 = AMD
// and 1 = COLAMD (also shown as the label). Models and matrices are built
// once per mesh, outside every timed region, and shared between benchmarks.
#include <bbfem/fem/element.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/scene/scene.hpp>
#include <bbfem/linalg/sparse_matrix.hpp>
#include <bbfem/mesh/tet_mesh.hpp>

#include <benchmark/benchmark.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace {

using namespace bbfem;

// ---------------------------------------------------------------------------
// Element matrices on one fixed, irregular (not axis-aligned) tet.

ElementGeometry fixed_tet_geometry() {
  Eigen::Matrix<double, 3, 4> x;
  x.col(0) << 0.0, 0.0, 0.0;
  x.col(1) << 1.0, 0.1, 0.05;
  x.col(2) << 0.2, 0.9, 0.1;
  x.col(3) << 0.1, 0.2, 1.1;
  return element_geometry(x);
}

const Lame kLame = lame_from_young_poisson(1e6, 0.3);

template <int P>
void element_stiffness_bench(benchmark::State& state) {
  ElementGeometry g = fixed_tet_geometry();
  Lame lame = kLame;
  for (auto _ : state) {
    benchmark::DoNotOptimize(g);
    benchmark::DoNotOptimize(lame);
    ElementMatrix<P> Ke = stiffness_matrix<P>(g, lame);
    benchmark::DoNotOptimize(Ke.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["nodes"] = kNodes<P>;
  state.counters["matrix_size"] = 3 * kNodes<P>;
}

void BM_ElementStiffnessP2(benchmark::State& state) { element_stiffness_bench<2>(state); }
void BM_ElementStiffnessP1(benchmark::State& state) { element_stiffness_bench<1>(state); }

void BM_ElementMassP2(benchmark::State& state) {
  ElementGeometry g = fixed_tet_geometry();
  double density = 1000;
  for (auto _ : state) {
    benchmark::DoNotOptimize(g);
    benchmark::DoNotOptimize(density);
    ScalarElementMatrix<2> Me = mass_matrix<2>(g, density);
    benchmark::DoNotOptimize(Me.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["nodes"] = kNodes<2>;
}

BENCHMARK(BM_ElementStiffnessP2);
BENCHMARK(BM_ElementStiffnessP1);
BENCHMARK(BM_ElementMassP2);

// ---------------------------------------------------------------------------
// Global assembly and pattern on a ~50k-tet P2 box (no clamping: every DOF
// free, the largest pattern for the mesh).

constexpr std::array<int, 3> kAssemblyCells = {40, 12, 18};  // 51,840 tets

const Model& assembly_model() {
  static const Model model =
      make_model(box_mesh(Vec3(4, 1, 1), kAssemblyCells), 2, MaterialSpec{}, {}, "bench");
  return model;
}

void model_counters(benchmark::State& state, const Model& m) {
  state.counters["tets"] = m.mesh.num_tets();
  state.counters["dofs"] = m.num_free();
  state.counters["nnz"] = m.pattern.nonzeros();
}

void BM_AssembleStiffnessP2(benchmark::State& state) {
  const Model& m = assembly_model();
  CscMatrix K;
  for (auto _ : state) {
    assemble_stiffness(m, K);
    benchmark::DoNotOptimize(K.values.data());
    benchmark::ClobberMemory();
  }
  model_counters(state, m);
  state.SetItemsProcessed(state.iterations() * m.mesh.num_tets());
  state.counters["elements_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * m.mesh.num_tets(), benchmark::Counter::kIsRate);
}

void BM_BuildPatternP2(benchmark::State& state) {
  const Model& m = assembly_model();
  for (auto _ : state) {
    CscMatrix pattern;
    ScatterMap scatter;
    build_pattern(m.space, m.dofs, pattern, scatter);
    benchmark::DoNotOptimize(pattern.row_index.data());
    benchmark::DoNotOptimize(scatter.block_offset.data());
    benchmark::ClobberMemory();
  }
  model_counters(state, m);
  state.counters["elements_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * m.mesh.num_tets(), benchmark::Counter::kIsRate);
}

/// What assemble_stiffness spends before the element loop: the copy of the
/// pattern (row indices and zero values) into K, into storage that already
/// has the right size as in BM_AssembleStiffnessP2.
void BM_CopyPatternP2(benchmark::State& state) {
  const Model& m = assembly_model();
  CscMatrix K = m.pattern;
  for (auto _ : state) {
    K = m.pattern;
    benchmark::DoNotOptimize(K.values.data());
    benchmark::ClobberMemory();
  }
  model_counters(state, m);
  state.SetBytesProcessed(state.iterations() *
                          static_cast<int64_t>(m.pattern.nonzeros() * (sizeof(int) + sizeof(double))));
}

// About a second per iteration: 3 iterations each.
BENCHMARK(BM_AssembleStiffnessP2)->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CopyPatternP2)->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BuildPatternP2)->Iterations(3)->Unit(benchmark::kMillisecond);

// ---------------------------------------------------------------------------
// KLU on clamped P2 boxes. Cells are cubes of edge 0.1; the x = 0 face is
// clamped in all components so K is non-singular.

std::array<int, 3> klu_cells(int tets) {
  switch (tets) {
    case 1080: return {10, 6, 3};
    case 4200: return {14, 10, 5};
    default: throw std::invalid_argument("bench: no box mesh registered for this tet count");
  }
}

struct KluCase {
  Model model;
  CscMatrix K;
  Eigen::VectorXd x_exact, rhs;  // rhs = K x_exact
};

const KluCase& klu_case(int tets) {
  static std::map<int, std::unique_ptr<KluCase>> cases;
  auto& slot = cases[tets];
  if (!slot) {
    const std::array<int, 3> cells = klu_cells(tets);
    const Vec3 size(0.1 * cells[0], 0.1 * cells[1], 0.1 * cells[2]);
    FixedSpec clamp;
    clamp.box.min = Vec3(-1e-9, -1, -1);
    clamp.box.max = Vec3(1e-9, 10, 10);
    auto c = std::make_unique<KluCase>(
        KluCase{make_model(box_mesh(size, cells), 2, MaterialSpec{}, {clamp}, "bench"), {}, {}, {}});
    assemble_stiffness(c->model, c->K);
    c->x_exact = Eigen::VectorXd::LinSpaced(c->model.num_free(), -1.0, 1.0);
    c->rhs.resize(c->model.num_free());
    c->K.multiply(c->x_exact, c->rhs);
    slot = std::move(c);
  }
  return *slot;
}

KluOrdering ordering_arg(const benchmark::State& state) {
  return state.range(1) == 0 ? KluOrdering::amd : KluOrdering::colamd;
}

void klu_counters(benchmark::State& state, const KluCase& c, const LinearSolver* solver) {
  model_counters(state, c.model);
  if (solver && solver->stats().factor_nonzeros > 0) {
    state.counters["factor_nnz"] = static_cast<double>(solver->stats().factor_nonzeros);
    state.counters["fill"] =
        static_cast<double>(solver->stats().factor_nonzeros) / c.K.nonzeros();
  }
  state.SetLabel(state.range(1) == 0 ? "amd" : "colamd");
}

/// Analysed and factored solvers, one per (tets, ordering), shared by the
/// refactor and solve benchmarks (and filled by BM_KluFactor's last
/// factorization) so that the 4k-tet factorization is not repeated.
std::map<std::pair<int, int>, std::unique_ptr<LinearSolver>>& factored_cache() {
  static std::map<std::pair<int, int>, std::unique_ptr<LinearSolver>> cache;
  return cache;
}

LinearSolver& factored_solver(int tets, int ordering_index) {
  auto& slot = factored_cache()[{tets, ordering_index}];
  if (!slot) {
    const KluCase& c = klu_case(tets);
    slot = make_klu_solver(ordering_index == 0 ? KluOrdering::amd : KluOrdering::colamd);
    slot->analyze(c.K);
    slot->factor(c.K);
  }
  return *slot;
}

void BM_KluAnalyze(benchmark::State& state) {
  const int tets = static_cast<int>(state.range(0));
  const KluCase& c = klu_case(tets);
  auto solver = make_klu_solver(ordering_arg(state));
  for (auto _ : state) solver->analyze(c.K);  // analyze() frees the previous analysis
  // The factor's nonzeros only when a factorization of this case already
  // exists (the analysis alone does not know them; factoring here would cost
  // the 4k-tet factorization once more).
  auto it = factored_cache().find({tets, static_cast<int>(state.range(1))});
  klu_counters(state, c, it != factored_cache().end() ? it->second.get() : nullptr);
}

void BM_KluFactor(benchmark::State& state) {
  const int tets = static_cast<int>(state.range(0));
  const KluCase& c = klu_case(tets);
  auto solver = make_klu_solver(ordering_arg(state));
  for (auto _ : state) {
    state.PauseTiming();
    solver->analyze(c.K);  // drops the numeric factorization: the next factor() is fresh
    state.ResumeTiming();
    solver->factor(c.K);
  }
  const LinearSolverStats& s = solver->stats();
  if (s.factorizations != static_cast<int>(state.iterations()) || s.refactorizations != 0) {
    state.SkipWithError("BM_KluFactor: factor() did not run a fresh factorization every time");
    return;
  }
  klu_counters(state, c, solver.get());
  state.counters["rcond"] = s.rcond;
  auto& slot = factored_cache()[{tets, static_cast<int>(state.range(1))}];
  if (!slot) slot = std::move(solver);
}

void BM_KluRefactor(benchmark::State& state) {
  const KluCase& c = klu_case(static_cast<int>(state.range(0)));
  LinearSolver& solver =
      factored_solver(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const LinearSolverStats before = solver.stats();
  for (auto _ : state) solver.factor(c.K);  // same pattern and values: klu_refactor
  const LinearSolverStats& s = solver.stats();
  const long refactors = s.refactorizations - before.refactorizations;
  const long fresh = s.factorizations - before.factorizations;
  if (refactors != static_cast<long>(state.iterations()) || fresh != 0) {
    state.SkipWithError("BM_KluRefactor: factor() fell back to a fresh factorization");
    return;
  }
  klu_counters(state, c, &solver);
  state.counters["rcond"] = s.rcond;
}

void BM_KluSolve(benchmark::State& state) {
  const KluCase& c = klu_case(static_cast<int>(state.range(0)));
  LinearSolver& solver =
      factored_solver(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  Eigen::VectorXd b;
  for (auto _ : state) {
    state.PauseTiming();
    b = c.rhs;
    state.ResumeTiming();
    solver.solve(b);
    benchmark::DoNotOptimize(b.data());
    benchmark::ClobberMemory();
  }
  klu_counters(state, c, &solver);
  // Relative error against the manufactured solution: a sanity check.
  state.counters["rel_error"] = (b - c.x_exact).norm() / c.x_exact.norm();
}

// The 1k-tet cases run as often as Google Benchmark likes; the 4k-tet
// factorizations take tens of seconds on a small machine, so their factor
// and refactor run once. Factorizations run first so that the refactor,
// solve and analyse benchmarks reuse them (see factored_cache).
BENCHMARK(BM_KluFactor)
    ->ArgNames({"tets", "ordering"})
    ->ArgsProduct({{1080}, {0, 1}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KluFactor)
    ->ArgNames({"tets", "ordering"})
    ->ArgsProduct({{4200}, {0, 1}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KluRefactor)
    ->ArgNames({"tets", "ordering"})
    ->ArgsProduct({{1080}, {0, 1}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KluRefactor)
    ->ArgNames({"tets", "ordering"})
    ->ArgsProduct({{4200}, {0, 1}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KluSolve)
    ->ArgNames({"tets", "ordering"})
    ->ArgsProduct({{1080, 4200}, {0, 1}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KluAnalyze)
    ->ArgNames({"tets", "ordering"})
    ->ArgsProduct({{1080, 4200}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
