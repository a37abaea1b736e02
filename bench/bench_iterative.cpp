// The pcg solver's preconditioners on P2 elasticity matrices of clamped box
// meshes (cells are cubes of edge 0.1, x = 0 face clamped; E = 1e6,
// nu = 0.3, rho = 1000): the effective matrix M + gamma^2 K of an ARKODE
// step (gamma 1e-4 and 1e-3 s) and the stiffness K alone.
//
//   bench_iterative --benchmark_filter='Setup|Solve' --benchmark_repetitions=3
//   bench_iterative --benchmark_filter='tets:4200'
//
// Setup: one preconditioner setup (AMG hierarchy, incomplete Cholesky,
// inverse diagonal); Solve: one solve of A x = b from x = 0 to the relative
// residual 1e-8 on that preconditioner (counter `iterations`). Arguments:
// (tets, preconditioner 0 amg / 1 ic / 2 jacobi, matrix 0 gamma 1e-4 /
// 1 gamma 1e-3 / 2 K). Models and matrices are built once per mesh, outside
// the timed regions.
#include <bbfem/fem/matrix_properties.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/mesh/tet_mesh.hpp>

#include <benchmark/benchmark.h>

#include <array>
#include <map>
#include <memory>
#include <stdexcept>

namespace {

using namespace bbfem;

std::array<int, 3> cells_of(int tets) {
  switch (tets) {
    case 4200: return {14, 10, 5};
    case 30720: return {32, 16, 10};
    default: throw std::invalid_argument("bench: no box mesh registered for this tet count");
  }
}

struct Case {
  Model model;
  MatrixProperties properties;
  std::array<CscMatrix, 3> A;  // gamma 1e-4, gamma 1e-3, K
  Eigen::VectorXd b;
};

const Case& case_of(int tets) {
  static std::map<int, std::unique_ptr<Case>> cases;
  auto& slot = cases[tets];
  if (!slot) {
    const std::array<int, 3> cells = cells_of(tets);
    FixedSpec clamp;
    clamp.box.min = Vec3(-1e-9, -1, -1);
    clamp.box.max = Vec3(1e-9, 100, 100);
    const Vec3 size(0.1 * cells[0], 0.1 * cells[1], 0.1 * cells[2]);
    slot = std::make_unique<Case>(Case{make_model(box_mesh(size, cells), 2, MaterialSpec{}, {clamp}, "bench"), {}, {}, {}});
    Case& c = *slot;
    c.properties = matrix_properties(c.model, true);
    CscMatrix K, M;
    assemble_stiffness(c.model, K);
    assemble_mass(c.model, M);
    for (int m = 0; m < 2; ++m) {
      const double gamma = m == 0 ? 1e-4 : 1e-3;
      c.A[m] = K;
      for (int k = 0; k < K.nonzeros(); ++k) c.A[m].values[k] = M.values[k] + gamma * gamma * K.values[k];
    }
    c.A[2] = K;
    c.b = Eigen::VectorXd::LinSpaced(K.n, -1.0, 1.0);
  }
  return *slot;
}

IterativeSolveOptions options_of(const benchmark::State& state) {
  IterativeSolveOptions o;
  o.preconditioner = state.range(1) == 0   ? Preconditioner::amg
                     : state.range(1) == 1 ? Preconditioner::incomplete_cholesky
                                           : Preconditioner::jacobi;
  o.rtol = 1e-8;
  o.max_iterations = 5000;
  return o;
}

void label(benchmark::State& state, const Case& c) {
  static const char* matrices[] = {"M+(1e-4)^2K", "M+(1e-3)^2K", "K"};
  state.SetLabel(std::string(preconditioner_key(options_of(state).preconditioner)) + " " + matrices[state.range(2)]);
  state.counters["dofs"] = c.model.num_free();
}

void Setup(benchmark::State& state) {
  const Case& c = case_of(static_cast<int>(state.range(0)));
  const CscMatrix& A = c.A[state.range(2)];
  for (auto _ : state) {
    state.PauseTiming();
    auto solver = make_pcg_solver(options_of(state));
    solver->analyze(A, c.properties);
    state.ResumeTiming();
    solver->factor(A);  // the first factor() builds the preconditioner
  }
  label(state, c);
}

void Solve(benchmark::State& state) {
  const Case& c = case_of(static_cast<int>(state.range(0)));
  const CscMatrix& A = c.A[state.range(2)];
  auto solver = make_pcg_solver(options_of(state));
  solver->analyze(A, c.properties);
  solver->factor(A);
  for (auto _ : state) {
    Eigen::VectorXd x = c.b;
    solver->solve(x);
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["iterations"] = solver->stats().last_iterations;
  label(state, c);
}

void cases(benchmark::internal::Benchmark* b) {
  for (int tets : {4200, 30720})
    for (int p = 0; p < 3; ++p) {
      if (p == 0 && !amg_available()) continue;
      for (int m = 0; m < 3; ++m) b->Args({tets, p, m});
    }
  b->ArgNames({"tets", "pc", "matrix"})->Unit(benchmark::kMillisecond)->Iterations(1);
}

BENCHMARK(Setup)->Apply(cases);
BENCHMARK(Solve)->Apply(cases);

}  // namespace

BENCHMARK_MAIN();
