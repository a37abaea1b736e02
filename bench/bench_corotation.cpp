// Cost of one corotational element evaluation: the consistent force (the
// exact energy gradient) against the source paper's force, alone and with
// each tangent (warped R K0 R^T, exact, projected), for P1 and P2 on one
// fixed deformed and rotated element.
//
//   bench_corotation --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// Arguments: (degree, force: 0 consistent / 1 paper, tangent: -1 none,
// 0 warped, 1 exact, 2 projected).
#include <bbfem/materials/corotation.hpp>
#include <bbfem/fem/element.hpp>

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>

namespace {

using namespace bbfem;

template <int P>
void evaluate(benchmark::State& state) {
  constexpr int N = kNodes<P>;
  Eigen::Matrix<double, 3, 4> c;
  c.col(0) << 0.0, 0.0, 0.0;
  c.col(1) << 1.0, 0.1, 0.05;
  c.col(2) << 0.2, 0.9, 0.1;
  c.col(3) << 0.1, 0.2, 1.1;
  const ElementGeometry g = element_geometry(c);
  const NodeMatrix<N> K0 = stiffness_matrix<P>(g, lame_from_young_poisson(1e6, 0.3));
  NodeVector<N> X;
  for (int k = 0; k < 4; ++k) X.template segment<3>(3 * k) = c.col(k);
  if constexpr (N == 10) {
    const int edges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
    for (int e = 0; e < 6; ++e) X.template segment<3>(12 + 3 * e) = 0.5 * (c.col(edges[e][0]) + c.col(edges[e][1]));
  }
  // 10 % deformation, then a rotation by 1 rad.
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(1.0, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  NodeVector<N> x;
  for (int i = 0; i < N; ++i) {
    const Eigen::Vector3d d(0.1 * std::sin(3.0 * i), 0.1 * std::cos(5.0 * i), 0.1 * std::sin(7.0 * i + 1));
    x.template segment<3>(3 * i) = Q * (X.template segment<3>(3 * i) + d);
  }
  CorotationOptions o;
  o.force = state.range(1) == 0 ? CorotationForce::consistent : CorotationForce::paper;
  const int tangent = static_cast<int>(state.range(2));
  if (tangent >= 0) o.tangent = static_cast<CorotationTangent>(tangent);
  NodeVector<N> f;
  NodeMatrix<N> K;
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.data());
    corotational_force<N>(K0, X, x, g.grad_lambda, o, f, tangent >= 0 ? &K : nullptr);
    benchmark::DoNotOptimize(f.data());
    benchmark::DoNotOptimize(K.data());
    benchmark::ClobberMemory();
  }
  static const char* forces[] = {"consistent", "paper"};
  static const char* tangents[] = {"force only", "warped", "exact", "projected"};
  state.SetLabel(std::string("P") + std::to_string(P) + " " + forces[state.range(1)] + ", " + tangents[tangent + 1]);
}

void BM_Corotation(benchmark::State& state) {
  if (state.range(0) == 1) evaluate<1>(state);
  else evaluate<2>(state);
}

void arguments(benchmark::internal::Benchmark* b) {
  for (int degree : {1, 2}) {
    for (int tangent : {-1, 0, 1}) b->Args({degree, 0, tangent})->Args({degree, 1, tangent});
    b->Args({degree, 0, 2});
  }
}
BENCHMARK(BM_Corotation)->Apply(arguments);

}  // namespace

BENCHMARK_MAIN();
