// The element loops alone: MechanicalSystem::internal_force (rotations,
// element forces, gather into the global vector) and
// internal_force_and_tangent (the same with the exact tangent, one element
// Hessian per element, scattered into the CSC matrix by colours) on
// corotational P2 boxes of ~4k and ~30k tets, with 1 and 2 threads.
//
//   bench_elements --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// Arguments (tets, threads). Counters: elements_per_s (element evaluations
// per second; for the tangent benchmark each is a force and a Hessian, so
// it is also the Hessian rate), colours and blocks of the model's
// colouring. BM_*Speedup alternate 1- and 2-thread calls in one loop and
// report speedup = t(1 thread) / t(2 threads), so that a busy machine
// weighs on both sides alike. The state is a rigid rotation plus a small
// stretch: no element needs the SVD.
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/mesh/tet_mesh.hpp>
#include <bbfem/util/parallel.hpp>
#include <bbfem/util/timer.hpp>

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>

#include <array>
#include <map>
#include <memory>
#include <stdexcept>

namespace {

using namespace bbfem;

std::array<int, 3> cells_for(int tets) {
  switch (tets) {
    case 4200: return {14, 10, 5};
    case 30720: return {32, 16, 10};
    default: throw std::invalid_argument("bench_elements: no box mesh registered for this tet count");
  }
}

struct Case {
  std::unique_ptr<MechanicalSystem> system;
  Eigen::VectorXd u, f;
  CscMatrix K;
};

Case& case_for(int tets) {
  static std::map<int, Case> cases;
  Case& c = cases[tets];
  if (!c.system) {
    const std::array<int, 3> cells = cells_for(tets);
    FixedSpec clamp;
    clamp.box.min = Vec3(-1e-9, -1, -1);
    clamp.box.max = Vec3(1e-9, 10, 10);
    MaterialSpec material;
    material.model = MaterialSpec::Model::corotational;
    Model model = make_model(box_mesh(Vec3(0.1 * cells[0], 0.1 * cells[1], 0.1 * cells[2]), cells), 2, material,
                             {clamp}, "bench");
    MechanicalOptions options;
    options.tangent = CorotationTangent::exact;
    const int n = model.num_free();
    const Eigen::Matrix3d Q = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    Eigen::VectorXd u_full(3 * model.space.num_control_points());
    for (int k = 0; k < model.space.num_control_points(); ++k) {
      const Vec3& X = model.space.rest_positions[k];
      u_full.segment<3>(3 * k) = Q * Eigen::Vector3d(1.01 * X.x(), X.y(), X.z()) - X;
    }
    c.u = restrict_to_free(model, u_full);
    c.system = std::make_unique<MechanicalSystem>(std::move(model), options, Eigen::VectorXd::Zero(n));
  }
  return c;
}

void counters(benchmark::State& state, const Case& c) {
  const Model& m = c.system->model();
  state.counters["tets"] = m.mesh.num_tets();
  state.counters["threads"] = c.system->counters().last_threads;
  state.counters["colours"] = m.colouring.num_colours();
  state.counters["blocks"] = m.colouring.num_blocks();
  state.counters["elements_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * m.mesh.num_tets(), benchmark::Counter::kIsRate);
}

bool use_threads(benchmark::State& state, int threads) {
  set_max_threads(threads);
  if (max_threads() != threads) {
    state.SkipWithError("cannot set the thread count (built without OpenMP?)");
    return false;
  }
  return true;
}

void BM_InternalForce(benchmark::State& state) {
  Case& c = case_for(static_cast<int>(state.range(0)));
  if (!use_threads(state, static_cast<int>(state.range(1)))) return;
  for (auto _ : state) {
    c.system->internal_force(c.u, c.f);
    benchmark::DoNotOptimize(c.f.data());
  }
  counters(state, c);
}

void BM_InternalForceAndTangent(benchmark::State& state) {
  Case& c = case_for(static_cast<int>(state.range(0)));
  if (!use_threads(state, static_cast<int>(state.range(1)))) return;
  for (auto _ : state) {
    c.system->internal_force_and_tangent(c.u, c.f, c.K);
    benchmark::DoNotOptimize(c.K.values.data());
  }
  counters(state, c);
}

template <bool kTangent>
void speedup(benchmark::State& state) {
  Case& c = case_for(static_cast<int>(state.range(0)));
  if (!use_threads(state, 2)) return;
  double seconds[2] = {0, 0};
  for (auto _ : state)
    for (int t = 0; t < 2; ++t) {
      set_max_threads(t + 1);
      Timer timer;
      if (kTangent) c.system->internal_force_and_tangent(c.u, c.f, c.K);
      else c.system->internal_force(c.u, c.f);
      seconds[t] += timer.seconds();
      benchmark::DoNotOptimize(c.f.data());
    }
  state.counters["tets"] = c.system->model().mesh.num_tets();
  state.counters["speedup"] = seconds[0] / seconds[1];
  const double per_call = static_cast<double>(state.iterations()) * c.system->model().mesh.num_tets();
  state.counters["elements_per_s_1"] = per_call / seconds[0];
  state.counters["elements_per_s_2"] = per_call / seconds[1];
}

void BM_InternalForceSpeedup(benchmark::State& state) { speedup<false>(state); }
void BM_InternalForceAndTangentSpeedup(benchmark::State& state) { speedup<true>(state); }

BENCHMARK(BM_InternalForce)
    ->ArgNames({"tets", "threads"})
    ->ArgsProduct({{4200, 30720}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_InternalForceAndTangent)
    ->ArgNames({"tets", "threads"})
    ->ArgsProduct({{4200, 30720}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_InternalForceSpeedup)->ArgNames({"tets"})->Arg(4200)->Arg(30720)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_InternalForceAndTangentSpeedup)
    ->ArgNames({"tets"})
    ->Arg(4200)
    ->Arg(30720)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
