// The parallel element loops (lib/fem/parallel_assembly.hpp): the block
// colouring is valid, and force, tangent, damping, effective matrix, energy
// and the other element sums are bitwise the same with 1 and 2 threads
// (set in-process, with a check that the loops really ran on 2).
#include "test_support.hpp"
#include "model_fixtures.hpp"
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/fem/parallel_assembly.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/util/parallel.hpp>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <vector>

namespace bbfem {
namespace {

/// Restores the thread count when the test ends.
class ThreadCount {
 public:
  ThreadCount() : saved_(max_threads()) {}
  ~ThreadCount() { set_max_threads(saved_); }
  ThreadCount(const ThreadCount&) = delete;
  ThreadCount& operator=(const ThreadCount&) = delete;

 private:
  int saved_;
};

bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  // (memcmp must not see an empty vector's null data())
  return a.size() == b.size() && (a.size() == 0 || std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0);
}
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  // (memcmp must not see an empty vector's null data())
  return a.size() == b.size() && (a.size() == 0 || std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0);
}

/// A box whose tets are renumbered at random, so that element order says
/// nothing about position (as for meshes from a mesher).
TetMesh shuffled_box(const Vec3& size, const std::array<int, 3>& cells, unsigned seed) {
  TetMesh mesh = box_mesh(size, cells);
  std::mt19937 rng(seed);
  std::shuffle(mesh.tets.begin(), mesh.tets.end(), rng);
  return mesh;
}

void expect_valid_colouring(const BBSpace& space) {
  const ElementColouring c = colour_elements(space);
  const int ne = space.num_elements();
  ASSERT_EQ(static_cast<int>(c.elements.size()), ne);
  ASSERT_EQ(c.colour_start.front(), 0);
  ASSERT_EQ(c.colour_start.back(), c.num_blocks());
  ASSERT_EQ(c.block_start.back(), ne);
  std::vector<int> seen(ne, 0);
  for (int e : c.elements) ++seen[e];
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), ne) << "every element in exactly one block";
  for (int b = 0; b < c.num_blocks(); ++b) {
    EXPECT_LE(c.block_start[b + 1] - c.block_start[b], kColouringBlockSize);
    EXPECT_TRUE(std::is_sorted(c.elements.begin() + c.block_start[b], c.elements.begin() + c.block_start[b + 1]));
  }
  // Within a colour, every control point is touched by one block at most.
  std::vector<int> owner(space.num_control_points());
  for (int col = 0; col < c.num_colours(); ++col) {
    std::fill(owner.begin(), owner.end(), -1);
    int clashes = 0;
    for (int b = c.colour_start[col]; b < c.colour_start[col + 1]; ++b)
      for (int q = c.block_start[b]; q < c.block_start[b + 1]; ++q)
        for (int i = 0; i < space.nodes_per_element; ++i) {
          int& o = owner[space.nodes(c.elements[q])[i]];
          if (o >= 0 && o != b) ++clashes;
          o = b;
        }
    EXPECT_EQ(clashes, 0) << "colour " << col;
  }
  // Blocks along the Morton curve keep the colours few (each a barrier).
  EXPECT_LE(c.num_colours(), 40);
}

TEST(Colouring, BlocksOfOneColourShareNoControlPoint) {
  for (int degree : {1, 2}) {
    SCOPED_TRACE(degree);
    expect_valid_colouring(make_bb_space(box_mesh(Vec3(2, 1, 1), {8, 4, 4}), degree));
    expect_valid_colouring(make_bb_space(shuffled_box(Vec3(1, 1, 1), {5, 5, 5}, 3), degree));
  }
}

TEST(Colouring, NodeIncidenceListsEverySlotInElementOrder) {
  const BBSpace space = make_bb_space(shuffled_box(Vec3(1, 1, 1), {3, 3, 3}, 5), 2);
  const NodeIncidence inc = node_incidence(space);
  const int N = space.nodes_per_element;
  ASSERT_EQ(static_cast<int>(inc.slot.size()), space.num_elements() * N);
  std::vector<int> seen(inc.slot.size(), 0);
  for (int n = 0; n < space.num_control_points(); ++n)
    for (int k = inc.start[n]; k < inc.start[n + 1]; ++k) {
      const int s = inc.slot[k];
      ++seen[s];
      EXPECT_EQ(space.nodes(s / N)[s % N], n);
      if (k > inc.start[n]) {
        EXPECT_LT(inc.slot[k - 1] / N, s / N);
      }
    }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), static_cast<long>(seen.size()));
}

/// Everything the parallel loops compute, at one state.
struct Results {
  Eigen::VectorXd f, f_tangent, f_projected, damping, scale_and_energy;
  std::vector<double> K, K_projected, A, det_F;
  Eigen::Vector3d linear_momentum, angular_momentum;
  int threads = 0;
};

Results evaluate(MechanicalSystem& s, const Eigen::VectorXd& u, const Eigen::VectorXd& v) {
  Results r;
  CscMatrix K, A;
  s.internal_force(u, r.f);
  r.threads = s.counters().last_threads;
  s.internal_force_and_tangent(u, r.f_tangent, K);
  r.K = K.values;
  if (!s.is_linear()) {
    s.internal_force_and_tangent(u, r.f_projected, K, s.semidefinite_tangent());
    r.K_projected = K.values;
    s.internal_force_and_tangent(u, r.f_tangent, K);  // D(u) back at the exact tangent's call
  }
  s.effective_matrix(1.0, 0.01, 1e-4, K, A);
  r.A = A.values;
  s.damping_force(u, v, r.damping);
  r.scale_and_energy = Eigen::Vector3d(s.internal_force_scale(u), s.elastic_energy(u), s.kinetic_energy(v));
  r.det_F = s.det_F(u);
  const MechanicalSystem::Momentum p = s.momentum(u, v);
  r.linear_momentum = p.linear;
  r.angular_momentum = p.angular;
  return r;
}

void expect_same_bits(const Results& a, const Results& b) {
  EXPECT_TRUE(same_bits(a.f, b.f)) << "internal force";
  EXPECT_TRUE(same_bits(a.f_tangent, b.f_tangent)) << "force with the tangent";
  EXPECT_TRUE(same_bits(a.f_projected, b.f_projected)) << "force with the semidefinite tangent";
  EXPECT_TRUE(same_bits(a.K, b.K)) << "tangent";
  EXPECT_TRUE(same_bits(a.K_projected, b.K_projected)) << "semidefinite tangent";
  EXPECT_TRUE(same_bits(a.A, b.A)) << "effective matrix (with D(u))";
  EXPECT_TRUE(same_bits(a.damping, b.damping)) << "damping force";
  EXPECT_TRUE(same_bits(a.scale_and_energy, b.scale_and_energy)) << "force scale, elastic and kinetic energy";
  EXPECT_TRUE(same_bits(a.det_F, b.det_F)) << "det F";
  EXPECT_TRUE(same_bits(Eigen::VectorXd(a.linear_momentum), Eigen::VectorXd(b.linear_momentum)));
  EXPECT_TRUE(same_bits(Eigen::VectorXd(a.angular_momentum), Eigen::VectorXd(b.angular_momentum)));
}

struct Case {
  int degree;
  MaterialSpec::Model material;
  double damping_stiffness;
};

class ThreadCountIndependence : public ::testing::TestWithParam<Case> {};

TEST_P(ThreadCountIndependence, OneAndTwoThreadsGiveTheSameBits) {
  if (!openmp_enabled()) GTEST_SKIP() << "built without OpenMP";
  const Case c = GetParam();
  // 8 x 4 x 4 cells, 768 tets (above kMinParallelElements), renumbered at
  // random, clamped at x = 0.
  FixedSpec clamp;
  clamp.box.min = Vec3(-1e-9, -1, -1);
  clamp.box.max = Vec3(1e-9, 2, 2);
  MaterialSpec material;
  material.model = c.material;
  const Model model = make_model(shuffled_box(Vec3(2, 1, 1), {8, 4, 4}, 11), c.degree, material, {clamp});
  ASSERT_GE(model.mesh.num_tets(), kMinParallelElements);
  MechanicalOptions options;
  options.tangent = CorotationTangent::exact;
  options.damping_mass = 0.1;
  options.damping_stiffness = c.damping_stiffness;
  MechanicalSystem system(model, options, Eigen::VectorXd::Zero(model.num_free()));
  // A large rotation and a random deformation that inverts some elements
  // (the SVD path), and a random velocity.
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> noise(-0.08, 0.08);
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  Eigen::VectorXd u_full(3 * model.space.num_control_points()), v_full(u_full.size());
  for (int n = 0; n < model.space.num_control_points(); ++n) {
    const Vec3& X = model.space.rest_positions[n];
    u_full.segment<3>(3 * n) = Q * X - X + Vec3(noise(rng), noise(rng), noise(rng));
    v_full.segment<3>(3 * n) = Vec3(noise(rng), noise(rng), noise(rng));
  }
  const Eigen::VectorXd u = restrict_to_free(model, u_full), v = restrict_to_free(model, v_full);

  ThreadCount restore;
  set_max_threads(1);
  const Results one = evaluate(system, u, v);
  set_max_threads(2);
  const Results two = evaluate(system, u, v);
  if (!system.is_linear()) {
    EXPECT_EQ(one.threads, 1);
    EXPECT_EQ(two.threads, 2) << "the element loop did not run on 2 threads";
    EXPECT_GT(system.counters().last_inverted, 0) << "the state should exercise the SVD path";
  }
  EXPECT_TRUE(same_bits(one.f, one.f_tangent)) << "f is the same with and without the tangent";
  expect_same_bits(one, two);
}

INSTANTIATE_TEST_SUITE_P(Materials, ThreadCountIndependence,
                         ::testing::Values(Case{2, MaterialSpec::Model::corotational, 1e-3},
                                           Case{1, MaterialSpec::Model::corotational, 1e-3},
                                           Case{2, MaterialSpec::Model::corotational, 0.0},
                                           Case{2, MaterialSpec::Model::linear, 1e-3}));

/// The linear material's f = K u and the damping force D v are gathered
/// column by column (K^T u, parallel): the same products added in the same
/// order as the column scatter K u only when K is bitwise symmetric.
TEST(ThreadCountIndependence, RestMatricesAreBitwiseSymmetric) {
  const Model model = make_model(shuffled_box(Vec3(2, 1, 1), {4, 2, 2}, 13), 2, MaterialSpec{}, {});
  CscMatrix K, M;
  assemble_stiffness(model, K);
  assemble_mass(model, M);
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(model.num_free(), -1.0, 2.0);
  for (const CscMatrix* A : {&K, &M}) {
    const Eigen::MatrixXd dense = A->to_dense();
    EXPECT_TRUE(dense == dense.transpose());
    Eigen::VectorXd scatter, gather;
    A->multiply(x, scatter);
    A->multiply_transposed(x, gather);
    EXPECT_TRUE(same_bits(scatter, gather));
  }
}

/// M and K are assembled with the element matrices computed in parallel
/// and scattered in element order: the bits of a plain serial loop.
TEST(ThreadCountIndependence, RestMatricesAreThoseOfASerialLoop) {
  if (!openmp_enabled()) GTEST_SKIP() << "built without OpenMP";
  const Model model = make_model(shuffled_box(Vec3(2, 1, 1), {8, 4, 4}, 19), 2, MaterialSpec{}, {});
  ASSERT_GE(model.mesh.num_tets(), kMinParallelElements);
  CscMatrix K_serial = model.pattern, M_serial = model.pattern;
  for (int e = 0; e < model.mesh.num_tets(); ++e) {
    const ElementData& d = model.elements[e];
    scatter_add(model.space, model.dofs, model.scatter, e, stiffness_matrix<2>(d.geometry, d.lame), 1.0, K_serial);
    scatter_add_scalar(model.space, model.dofs, model.scatter, e, mass_matrix<2>(d.geometry, d.density), 1.0,
                       M_serial);
  }
  ThreadCount restore;
  for (int threads : {1, 2}) {
    set_max_threads(threads);
    CscMatrix K, M;
    assemble_stiffness(model, K);
    assemble_mass(model, M);
    EXPECT_TRUE(same_bits(K.values, K_serial.values)) << threads << " threads";
    EXPECT_TRUE(same_bits(M.values, M_serial.values)) << threads << " threads";
  }
}

/// CHOLMOD caps BLAS (and OpenMP, which the OpenMP build of OpenBLAS
/// follows) at one thread during a solve: the caller's thread count must
/// be back afterwards, whichever count OpenBLAS had.
TEST(ThreadCountIndependence, CholmodSolvesKeepTheCallersThreadCount) {
  if (!openmp_enabled()) GTEST_SKIP() << "built without OpenMP";
  const Model model = make_model(box_mesh(Vec3(1, 1, 1), {3, 3, 3}), 2, MaterialSpec{}, {});
  CscMatrix K, M;
  assemble_stiffness(model, K);
  assemble_mass(model, M);
  for (std::size_t k = 0; k < K.values.size(); ++k) K.values[k] += 1e3 * M.values[k];  // SPD
  auto solver = make_cholmod_solver();
  solver->analyze(K, MatrixProperties{true, {}, {}});
  ThreadCount restore;
  for (int threads : {2, 1, 2}) {
    set_max_threads(threads);
    solver->factor(K);
    Eigen::VectorXd b = Eigen::VectorXd::Ones(model.num_free());
    solver->solve(b);
    EXPECT_EQ(max_threads(), threads);
  }
}

}  // namespace
}  // namespace bbfem
