// The phases of one Newton iteration of an implicit step, per linear
// solver, on corotational P2 box meshes of about 1k, 4k, 12k and 30k tets
// (cells of edge 0.1 m, 6 tets per cell, clamped on the x = 0 face):
//
//   tets    cells          free DOFs
//   1,080   10 x  6 x  3     5,460
//   4,200   14 x 10 x  5    19,404
//   11,520  16 x 12 x 10    50,400
//   30,720  20 x 16 x 16   130,680
//
// (the counters tets and dofs of every benchmark). The
// state is a bent beam, u_z = -0.1 x^2 / L (tip deflection 10 % of the
// length L), so every element rotates; the effective matrix is implicit
// Euler's A = M + h^2 K(u) at h = 0.01 s (BENCH_SOLVERS_DT). Per mesh:
//   forces/tets:N            rotations and internal forces, internal_force
//   tangent/tets:N           internal_force_and_tangent + effective_matrix
//                            (element Hessians and the refill of A; the
//                            counters kernel_ms, scatter_ms, effective_ms
//                            split it)
//   rest/tets:N              the rest of the iteration: the residual's
//                            M a product and vector sums, the update, a norm
//   analyze/S/tets:N         symbolic analysis (once per run, not per iteration)
//   factor/S/tets:N          one numeric factorization of A as a Newton loop
//                            calls it (KLU: a refactorization on the kept
//                            pivot order), or a preconditioner setup
//   solve/S/tets:N           one solve A x = b from x = 0 (an iterative solver
//                            to a relative residual of BENCH_SOLVERS_TOL, 1e-8)
// for every solver S of solvers() below. Factorization, analysis and solve
// are timed call by call (manual time); run with repetitions and read the
// medians:
//
//   bench_solvers --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
//   bench_solvers --benchmark_filter='tets:1080/' --benchmark_repetitions=5
//   scripts/bench_table.py --solvers build/bin/bench_solvers   (the README table)
//
// KLU runs up to 4,200 tets: one KLU factorization takes minutes at 11,520
// tets (271 s measured on 2 shared cores). BENCH_SOLVERS_KLU_MAX_TETS=11520
// includes it (then run it with --benchmark_repetitions=1: every
// repetition is one call, after an untimed first factorization).
// Models, matrices and factored solvers are built once per mesh, outside
// every timed region; a mesh's data is freed when the next mesh is built.
#include <bbfem/fem/matrix_properties.hpp>
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/mesh/tet_mesh.hpp>
#include <bbfem/util/timer.hpp>

#include <benchmark/benchmark.h>

#include <Eigen/Core>

#include <array>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace {

using namespace bbfem;

/// The solvers compared, one line each: the name used in the benchmark
/// names, how to make one, and the largest mesh (tets) it runs on (0: all;
/// -1: none, not in this build).
struct SolverEntry {
  const char* name;
  std::function<std::unique_ptr<LinearSolver>()> make;
  int max_tets;
};

int klu_max_tets() {
  const char* s = std::getenv("BENCH_SOLVERS_KLU_MAX_TETS");
  return s ? std::atoi(s) : 4200;
}

std::unique_ptr<LinearSolver> pcg(Preconditioner p) {
  IterativeSolveOptions o;
  o.preconditioner = p;
  return make_pcg_solver(o);
}

const std::vector<SolverEntry>& solvers() {
  static const std::vector<SolverEntry> list = {
      {"klu", [] { return make_klu_solver(); }, klu_max_tets()},
      {"cholmod", [] { return make_cholmod_solver(); }, 0},
      {"pcg-jacobi", [] { return pcg(Preconditioner::jacobi); }, 0},
      {"pcg-ic", [] { return pcg(Preconditioner::incomplete_cholesky); }, 0},
      {"pcg-amg", [] { return pcg(Preconditioner::amg); }, amg_available() ? 0 : -1},
  };
  return list;
}

struct MeshSize {
  int tets;
  std::array<int, 3> cells;
};

constexpr std::array<MeshSize, 4> kMeshes = {{{1080, {10, 6, 3}},
                                              {4200, {14, 10, 5}},
                                              {11520, {16, 12, 10}},
                                              {30720, {20, 16, 16}}}};

double env_number(const char* name, double fallback) {
  const char* s = std::getenv(name);
  return s ? std::atof(s) : fallback;
}

const double kStep = env_number("BENCH_SOLVERS_DT", 0.01);
const double kSolveTolerance = env_number("BENCH_SOLVERS_TOL", 1e-8);

/// One mesh with the state and matrices of a Newton iteration, and the
/// solvers analysed and factored on its A.
struct Case {
  std::unique_ptr<MechanicalSystem> system;
  Eigen::VectorXd u, a, f, b;
  CscMatrix K, A;
  // Refilled by the forces and tangent benchmarks: allocated once, as a
  // Newton loop keeps them (a first fill of a 30k-tet matrix page-faults).
  Eigen::VectorXd f_work;
  CscMatrix K_work, A_work;
  std::map<std::string, std::unique_ptr<LinearSolver>> factored;
};

std::unique_ptr<Case>& current_case() {
  static std::unique_ptr<Case> c;
  return c;
}
int current_tets = 0;

Case& mesh_case(const MeshSize& size) {
  std::unique_ptr<Case>& c = current_case();
  if (c && current_tets == size.tets) return *c;
  c.reset();  // free the previous mesh first
  const Vec3 extent(0.1 * size.cells[0], 0.1 * size.cells[1], 0.1 * size.cells[2]);
  MaterialSpec m;
  m.model = MaterialSpec::Model::corotational;
  FixedSpec clamp;
  clamp.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 10, 10)};
  Model model = make_model(box_mesh(extent, size.cells), 2, m, {clamp}, "bench_solvers");
  if (model.mesh.num_tets() != size.tets) throw std::logic_error("bench_solvers: unexpected tet count");

  Eigen::VectorXd bend = Eigen::VectorXd::Zero(3 * model.space.num_control_points());
  for (int i = 0; i < model.space.num_control_points(); ++i) {
    const double x = model.space.rest_positions[i].x();
    bend[3 * i + 2] = -0.1 * x * x / extent.x();
  }
  auto next = std::make_unique<Case>();
  next->u = restrict_to_free(model, bend);
  Eigen::VectorXd g = restrict_to_free(model, gravity_load(model, Vec3(0, 0, -9.81)));
  next->system = std::make_unique<MechanicalSystem>(std::move(model), MechanicalOptions{}, std::move(g));
  MechanicalSystem& s = *next->system;
  next->a = Eigen::VectorXd::Zero(s.size());
  s.internal_force_and_tangent(next->u, next->f, next->K);
  s.effective_matrix(1.0, 0.0, kStep * kStep, next->K, next->A);
  next->b = s.external_force() - next->f;  // the residual of a = 0, the Newton right-hand side
  next->f_work = next->f;
  next->K_work = next->K;
  next->A_work = next->A;
  c = std::move(next);
  current_tets = size.tets;
  return *c;
}

LinearSolver& factored_solver(Case& c, const SolverEntry& entry) {
  auto& slot = c.factored[entry.name];
  if (!slot) {
    slot = entry.make();
    slot->analyze(c.A, matrix_properties(c.system->model(), c.system->symmetric_tangent()));
    slot->factor(c.A);
  }
  return *slot;
}

void mesh_counters(benchmark::State& state, const Case& c) {
  state.counters["tets"] = c.system->model().mesh.num_tets();
  state.counters["dofs"] = c.system->size();
  state.counters["nnz"] = c.A.nonzeros();
}

void element_rate(benchmark::State& state, const Case& c) {
  state.counters["elements_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * c.system->model().mesh.num_tets(),
                         benchmark::Counter::kIsRate);
}

void forces(benchmark::State& state, MeshSize size) {
  Case& c = mesh_case(size);
  Eigen::VectorXd& f = c.f_work;
  for (auto _ : state) {
    c.system->internal_force(c.u, f);
    benchmark::DoNotOptimize(f.data());
  }
  mesh_counters(state, c);
  element_rate(state, c);
}

void tangent(benchmark::State& state, MeshSize size) {
  Case& c = mesh_case(size);
  Eigen::VectorXd& f = c.f_work;
  CscMatrix &K = c.K_work, &A = c.A_work;
  const MechanicalCounters before = c.system->counters();
  double effective = 0;
  for (auto _ : state) {
    c.system->internal_force_and_tangent(c.u, f, K);
    const Timer t;
    c.system->effective_matrix(1.0, 0.0, kStep * kStep, K, A);
    effective += t.seconds();
    benchmark::DoNotOptimize(A.values.data());
  }
  // Where a call's time goes: the element kernels (rotations, forces,
  // Hessians), their scatter into f and K, and A = M + h^2 K.
  const MechanicalCounters& after = c.system->counters();
  const double per = 1e3 / static_cast<double>(state.iterations());
  state.counters["kernel_ms"] = (after.seconds_forces - before.seconds_forces) * per;
  state.counters["scatter_ms"] = (after.seconds_assembly - before.seconds_assembly) * per;
  state.counters["effective_ms"] = effective * per;
  mesh_counters(state, c);
  element_rate(state, c);
}

void rest(benchmark::State& state, MeshSize size) {
  Case& c = mesh_case(size);
  const Eigen::VectorXd du = Eigen::VectorXd::Constant(c.system->size(), 1e-6);
  Eigen::VectorXd Ma(c.system->size()), r(c.system->size()), u_next(c.system->size());
  for (auto _ : state) {
    c.system->mass().multiply(c.a, Ma);
    r = Ma + c.f - c.system->external_force();
    u_next = c.u + du;
    benchmark::DoNotOptimize(r.norm());
    benchmark::DoNotOptimize(u_next.data());
  }
  mesh_counters(state, c);
}

void solver_counters(benchmark::State& state, const Case& c, const LinearSolver& s) {
  mesh_counters(state, c);
  const LinearSolverStats& st = s.stats();
  if (st.factor_nonzeros > 0) state.counters["factor_nnz"] = static_cast<double>(st.factor_nonzeros);
  state.counters["fallbacks"] = static_cast<double>(st.fallbacks);
  if (s.is_iterative() && st.solves > 0)
    state.counters["iterations_per_solve"] = static_cast<double>(st.iterations) / st.solves;
  state.SetLabel(s.name());
}

void analyze(benchmark::State& state, MeshSize size, const SolverEntry* entry) {
  Case& c = mesh_case(size);
  std::unique_ptr<LinearSolver> s = entry->make();
  const MatrixProperties properties = matrix_properties(c.system->model(), c.system->symmetric_tangent());
  for (auto _ : state) {
    const Timer t;
    s->analyze(c.A, properties);
    state.SetIterationTime(t.seconds());
  }
  solver_counters(state, c, factored_solver(c, *entry));
}

/// A direct solver's numeric factorization; an iterative solver's
/// preconditioner setup, timed on a fresh solver per call (its factor()
/// otherwise keeps the preconditioner and only copies the values).
void factor(benchmark::State& state, MeshSize size, const SolverEntry* entry) {
  Case& c = mesh_case(size);
  LinearSolver& s = factored_solver(c, *entry);
  if (s.is_iterative()) {
    const MatrixProperties properties = matrix_properties(c.system->model(), c.system->symmetric_tangent());
    for (auto _ : state) {
      std::unique_ptr<LinearSolver> fresh = entry->make();
      fresh->analyze(c.A, properties);
      const Timer t;
      fresh->factor(c.A);
      state.SetIterationTime(t.seconds());
    }
    state.counters["fresh_share"] = 1;
    solver_counters(state, c, s);
    return;
  }
  const LinearSolverStats before = s.stats();
  for (auto _ : state) {
    const Timer t;
    s.factor(c.A);
    state.SetIterationTime(t.seconds());
  }
  const LinearSolverStats& after = s.stats();
  state.counters["fresh_share"] =
      static_cast<double>(after.factorizations - before.factorizations) / static_cast<double>(state.iterations());
  solver_counters(state, c, s);
}

void solve(benchmark::State& state, MeshSize size, const SolverEntry* entry) {
  Case& c = mesh_case(size);
  LinearSolver& s = factored_solver(c, *entry);
  Eigen::VectorXd x(c.b.size());
  for (auto _ : state) {
    x.setZero();
    const Timer t;
    s.solve(c.b, x, kSolveTolerance);
    state.SetIterationTime(t.seconds());
    benchmark::DoNotOptimize(x.data());
  }
  Eigen::VectorXd Ax(x.size());
  c.A.multiply(x, Ax);
  state.counters["rel_residual"] = (c.b - Ax).norm() / c.b.norm();
  solver_counters(state, c, s);
}

void register_all() {
  for (const MeshSize& size : kMeshes) {
    const std::string tag = "/tets:" + std::to_string(size.tets);
    benchmark::RegisterBenchmark(("forces" + tag).c_str(), forces, size)->Unit(benchmark::kMillisecond)->UseRealTime();
    benchmark::RegisterBenchmark(("tangent" + tag).c_str(), tangent, size)->Unit(benchmark::kMillisecond)->UseRealTime();
    benchmark::RegisterBenchmark(("rest" + tag).c_str(), rest, size)->Unit(benchmark::kMillisecond)->UseRealTime();
    for (const SolverEntry& entry : solvers()) {
      if (entry.max_tets < 0 || (entry.max_tets > 0 && size.tets > entry.max_tets)) continue;
      const std::string mid = std::string("/") + entry.name + tag;
      benchmark::RegisterBenchmark(("analyze" + mid).c_str(), analyze, size, &entry)
          ->Unit(benchmark::kMillisecond)->UseManualTime();
      benchmark::RegisterBenchmark(("factor" + mid).c_str(), factor, size, &entry)
          ->Unit(benchmark::kMillisecond)->UseManualTime();
      benchmark::RegisterBenchmark(("solve" + mid).c_str(), solve, size, &entry)
          ->Unit(benchmark::kMillisecond)->UseManualTime();
    }
  }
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
