// Assembly into the fixed CSC pattern against a dense reference, DOF
// elimination, boundary faces and body forces.
#include <bbfem/fem/boundary.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/fem/probe.hpp>
#include <bbfem/util/error.hpp>

#include <gtest/gtest.h>

#include <iostream>
#include <random>

namespace bbfem {
namespace {

/// Dense global K over all DOFs by summing element matrices, the obvious way.
Eigen::MatrixXd dense_stiffness(const Model& m) {
  const int n = 3 * m.space.num_control_points();
  const int N = m.space.nodes_per_element;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
  for (int e = 0; e < m.mesh.num_tets(); ++e) {
    const Eigen::MatrixXd Ke = element_stiffness(m, e);
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j)
        K.block<3, 3>(3 * m.space.nodes(e)[i], 3 * m.space.nodes(e)[j]) += Ke.block<3, 3>(3 * i, 3 * j);
  }
  return K;
}

class Assembly : public ::testing::TestWithParam<int> {};

TEST_P(Assembly, MatchesDenseSumWithPartiallyClampedNodes) {
  const int degree = GetParam();
  FixedSpec wall;  // fully clamped face
  wall.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 2, 2)};
  FixedSpec sym;  // only z on the bottom face: rows with 1 or 2 free components
  sym.box = {Vec3(-1, -1, -1e-9), Vec3(2, 2, 1e-9)};
  sym.components = {false, false, true};
  FixedSpec line;  // x and y on one edge line
  line.box = {Vec3(-1, -1e-9, -1), Vec3(2, 1e-9, 1e-9)};
  line.components = {true, true, false};
  const Model m = make_model(box_mesh(Vec3(1, 0.7, 0.4), {3, 2, 2}), degree, MaterialSpec{}, {wall, sym, line});
  CscMatrix K;
  assemble_stiffness(m, K);
  const Eigen::MatrixXd ref = dense_stiffness(m);
  std::vector<int> free;
  for (std::size_t i = 0; i < m.dofs.free_index.size(); ++i)
    if (m.dofs.free_index[i] >= 0) free.push_back(static_cast<int>(i));
  ASSERT_EQ(static_cast<int>(free.size()), K.n);
  ASSERT_LT(K.n, static_cast<int>(m.dofs.free_index.size()));
  for (int c = 0; c < K.n; ++c) {
    for (int k = K.col_start[c] + 1; k < K.col_start[c + 1]; ++k) ASSERT_LT(K.row_index[k - 1], K.row_index[k]);
  }
  const Eigen::MatrixXd Kd = K.to_dense();
  double scale = ref.cwiseAbs().maxCoeff(), err = 0;
  for (int a = 0; a < K.n; ++a)
    for (int b = 0; b < K.n; ++b) err = std::max(err, std::abs(Kd(a, b) - ref(free[a], free[b])));
  EXPECT_LT(err, 1e-14 * scale);
  // The pattern is exactly the structural nonzeros of the dense sum: the
  // free-DOF pairs whose nodes share an element (all 3 x 3 components),
  // whatever their values (an exact cancellation keeps its entry).
  const int n_all = 3 * m.space.num_control_points();
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> coupled =
      Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>::Constant(n_all, n_all, false);
  for (int e = 0; e < m.mesh.num_tets(); ++e)
    for (int i = 0; i < m.space.nodes_per_element; ++i)
      for (int j = 0; j < m.space.nodes_per_element; ++j)
        coupled.block<3, 3>(3 * m.space.nodes(e)[i], 3 * m.space.nodes(e)[j]).setConstant(true);
  int structural = 0;
  for (int a = 0; a < K.n; ++a)
    for (int b = 0; b < K.n; ++b) {
      structural += coupled(free[a], free[b]);
      // every numerical nonzero of the reference is reached by a coupling
      if (ref(free[a], free[b]) != 0) {
        ASSERT_TRUE(coupled(free[a], free[b])) << a << ", " << b;
      }
    }
  ASSERT_EQ(K.nonzeros(), static_cast<int>(K.values.size()));
  EXPECT_EQ(K.nonzeros(), structural);
  for (int c = 0; c < K.n; ++c)
    for (int k = K.col_start[c]; k < K.col_start[c + 1]; ++k)
      ASSERT_TRUE(coupled(free[K.row_index[k]], free[c])) << "pattern entry " << K.row_index[k] << ", " << c;
}

TEST_P(Assembly, MassTotalsRhoVolumePerComponent) {
  const int degree = GetParam();
  MaterialSpec mat;
  mat.density = 7.5;
  const Model m = make_model(box_mesh(Vec3(1, 0.7, 0.4), {3, 2, 2}), degree, mat, {});
  CscMatrix M;
  assemble_mass(m, M);
  double total = 0;
  for (double v : M.values) total += v;
  EXPECT_NEAR(total, 3 * 7.5 * 0.28, 1e-12);
  const Eigen::VectorXd g = gravity_load(m, Eigen::Vector3d(0, 0, -9.81));
  double fz = 0;
  for (int n = 0; n < m.space.num_control_points(); ++n) fz += g[3 * n + 2];
  EXPECT_NEAR(fz, -9.81 * 7.5 * 0.28, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Degrees, Assembly, ::testing::Values(1, 2));

TEST(Model, RegionsOverrideMaterialByCentroid) {
  MaterialSpec mat;
  mat.young = 1e6;
  MaterialRegion stiff;
  stiff.box = {Vec3(0.5, -1, -1), Vec3(2, 2, 2)};
  stiff.young = 1e9;
  stiff.density = 5;
  mat.regions.push_back(stiff);
  const Model m = make_model(box_mesh(Vec3(1, 1, 1), {2, 1, 1}), 2, mat, {});
  const Lame soft = lame_from_young_poisson(1e6, mat.poisson), hard = lame_from_young_poisson(1e9, mat.poisson);
  for (int e = 0; e < m.mesh.num_tets(); ++e) {
    double cx = 0;
    for (int v : m.mesh.tets[e]) cx += m.mesh.vertices[v].x() / 4;
    const bool right = cx > 0.5;
    EXPECT_DOUBLE_EQ(m.elements[e].lame.mu, right ? hard.mu : soft.mu);
    EXPECT_DOUBLE_EQ(m.elements[e].density, right ? 5 : mat.density);
  }
}

TEST(Model, EmptyFixedRegionIsAnError) {
  FixedSpec f;
  f.box = {Vec3(5, 5, 5), Vec3(6, 6, 6)};
  try {
    make_model(box_mesh(Vec3(1, 1, 1), {1, 1, 1}), 2, MaterialSpec{}, {FixedSpec{}, f}, "s.json");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("s.json: fixed[1]"), std::string::npos) << e.what();
  }
}

/// The InputError make_model throws for this input (fails the test if none).
std::string model_error(TetMesh mesh, int degree, const MaterialSpec& material,
                        const std::vector<FixedSpec>& fixed = {}) {
  try {
    make_model(std::move(mesh), degree, material, fixed);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "make_model accepted the input";
  return "";
}

TEST(Model, InvalidInputIsRefusedWithMessagesForACppCaller) {
  const TetMesh box = box_mesh(Vec3(1, 1, 1), {1, 1, 1});
  TetMesh unused = box;
  unused.vertices.push_back(Vec3(9, 9, 9));
  // The library no longer reaches KLU with a vertex no tet uses (a singular
  // matrix, "klu_factor failed"): it names the vertex and the remedy.
  EXPECT_EQ(model_error(unused, 2, MaterialSpec{}),
            "make_model: mesh: 1 vertices are used by no tetrahedron (the first is vertex 8); drop them with "
            "remove_unused_vertices()");
  TetMesh out_of_range = box;
  out_of_range.tets[2][1] = 42;
  EXPECT_EQ(model_error(out_of_range, 2, MaterialSpec{}), "make_model: mesh: tetrahedron 2 names vertex 42 of 8");
  EXPECT_EQ(model_error(TetMesh{}, 2, MaterialSpec{}), "make_model: mesh: has no tetrahedra");
  EXPECT_EQ(model_error(box, 3, MaterialSpec{}), "make_model: degree: expected 1 or 2, got 3");
  MaterialSpec soft;
  soft.young = -1;
  EXPECT_EQ(model_error(box, 2, soft).rfind("make_model: material.young: expected a positive Young's modulus", 0),
            0u);
  MaterialSpec region;
  MaterialRegion half;
  half.box = Box{Vec3::Zero(), Vec3::Ones()};
  half.poisson = 0.5;
  region.regions.push_back(half);
  EXPECT_EQ(model_error(box, 2, region).rfind("make_model: material.regions[0].poisson: expected a Poisson ratio", 0),
            0u);
  MaterialSpec threshold;
  threshold.inversion_threshold = 1.5;
  EXPECT_EQ(model_error(box, 2, threshold).rfind("make_model: material.inversion_threshold:", 0), 0u);
  FixedSpec nowhere;
  nowhere.box = {Vec3(5, 5, 5), Vec3(6, 6, 6)};
  EXPECT_EQ(model_error(box, 2, MaterialSpec{}, {nowhere}),
            "make_model: fixed[0]: the region contains no control point of the mesh");
}

TEST(Model, KeepsTheMaterialItWasBuiltWith) {
  MaterialSpec mat;
  mat.model = MaterialSpec::Model::corotational;
  mat.corotation = CorotationForce::paper;
  mat.inversion_threshold = 0.2;
  const Model m = make_model(box_mesh(Vec3(1, 1, 1), {1, 1, 1}), 1, mat, {});
  EXPECT_EQ(m.material.model, MaterialSpec::Model::corotational);
  EXPECT_EQ(m.material.corotation, CorotationForce::paper);
  EXPECT_EQ(m.material.inversion_threshold, 0.2);
}

TEST(BoundaryFaces, BoxHasTwoTrianglesPerCellFace) {
  const TetMesh m = box_mesh(Vec3(1, 1, 1), {3, 2, 4});
  EXPECT_EQ(boundary_faces(m).size(), 2u * 2 * (3 * 2 + 2 * 4 + 3 * 4));
}

TEST(TetMesh, UnusedVerticesAreDroppedAndTheRestRenumbered) {
  TetMesh m = box_mesh(Vec3(1, 1, 1), {1, 1, 1});
  const TetMesh original = m;
  m.vertices.insert(m.vertices.begin() + 3, Vec3(9, 9, 9));  // unused, in the middle
  for (Tet& t : m.tets)
    for (int& v : t) v += v >= 3;
  m.vertices.push_back(Vec3(7, 7, 7));  // unused, at the end
  EXPECT_EQ(remove_unused_vertices(m), 2);
  EXPECT_EQ(m.vertices, original.vertices);
  EXPECT_EQ(m.tets, original.tets);
  EXPECT_EQ(remove_unused_vertices(m), 0);
}

TEST(BoxMesh, ConformingAndPositive) {
  const TetMesh m = box_mesh(Vec3(2, 1, 0.5), {4, 3, 2});
  EXPECT_NO_THROW(validate_mesh(m, "box"));
  double v = 0;
  for (int t = 0; t < m.num_tets(); ++t) v += tet_volume(m, t);
  EXPECT_NEAR(v, 1.0, 1e-14);
  // Conformity: every interior face is shared by exactly two tets, so the
  // boundary faces are just those of the box surface.
  EXPECT_EQ(boundary_faces(m).size(), 2u * 2 * (4 * 3 + 3 * 2 + 4 * 2));
}

TEST(BBSpace, EdgeControlPointsAtMidpointsAndShared) {
  const TetMesh mesh = box_mesh(Vec3(1, 1, 1), {2, 2, 2});
  const BBSpace s = make_bb_space(mesh, 2);
  // Euler: V - E + F - T = 1 for a ball.
  const int T = mesh.num_tets(), V = mesh.num_vertices(), E = static_cast<int>(s.edges.size());
  const int F = (4 * T + static_cast<int>(boundary_faces(mesh).size())) / 2;
  EXPECT_EQ(V - E + F - T, 1);
  EXPECT_EQ(s.num_control_points(), V + E);
  for (int e = 0; e < T; ++e)
    for (int k = 0; k < 6; ++k) {
      const Vec3 mid = 0.5 * (mesh.vertices[mesh.tets[e][kTetEdges[k][0]]] + mesh.vertices[mesh.tets[e][kTetEdges[k][1]]]);
      EXPECT_LT((s.rest_positions[s.nodes(e)[4 + k]] - mid).norm(), 1e-15);
    }
}

// ---- Probes away from vertices, face-load weights per node ----

/// A quadratic vector field: one polynomial per component, all ten monomials.
Vec3 quadratic(const Vec3& x) {
  const double a = x.x(), b = x.y(), c = x.z();
  return Vec3(1 + 2 * a - b + 0.5 * c + a * a - 3 * a * b + b * c + 0.25 * c * c,
              -0.3 + b * b - 2 * a * c + 4 * c + 0.7 * a * b - a * a,
              2 - a + 3 * b * b + 1.5 * a * c - c * c + b * c);
}

TEST(Probe, InteriorPointsOfQuadraticElementsEvaluateAQuadraticExactly) {
  // P2 Bernstein-Bezier reproduces quadratics. Its coefficients are not
  // nodal values: corners b_i = q(x_i), edges b_ij = 2 q(mid) - (q_i + q_j)/2.
  const Model m = make_model(box_mesh(Vec3(1, 0.6, 0.4), {2, 2, 1}), 2, MaterialSpec{}, {});
  Eigen::VectorXd u = Eigen::VectorXd::Zero(3 * m.space.num_control_points());
  for (int e = 0; e < m.mesh.num_tets(); ++e) {
    const int* nodes = m.space.nodes(e);
    for (int i = 0; i < 4; ++i) u.segment<3>(3 * nodes[i]) = quadratic(m.space.rest_positions[nodes[i]]);
    for (int k = 0; k < 6; ++k) {
      const Vec3 qa = quadratic(m.space.rest_positions[nodes[kTetEdges[k][0]]]);
      const Vec3 qb = quadratic(m.space.rest_positions[nodes[kTetEdges[k][1]]]);
      u.segment<3>(3 * nodes[4 + k]) = 2 * quadratic(m.space.rest_positions[nodes[4 + k]]) - 0.5 * (qa + qb);
    }
  }
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> uniform(0.05, 1.0);
  double worst = 0;
  for (int n = 0; n < 200; ++n) {
    const int e = static_cast<int>(rng() % static_cast<unsigned>(m.mesh.num_tets()));
    Eigen::Vector4d lambda(uniform(rng), uniform(rng), uniform(rng), uniform(rng));
    lambda /= lambda.sum();  // strictly inside
    Vec3 x = Vec3::Zero();
    for (int i = 0; i < 4; ++i) x += lambda[i] * m.mesh.vertices[m.mesh.tets[e][i]];
    const auto at = locate_point(m.mesh, x);
    ASSERT_TRUE(at.has_value());
    EXPECT_GT(at->lambda.minCoeff(), 0.0);  // found inside an element, not on a face
    const Vec3 got = evaluate_field(m, *at, u);
    worst = std::max(worst, (got - quadratic(x)).norm());
    EXPECT_LT((got - quadratic(x)).norm(), 1e-12) << "at " << x.transpose();
  }
  // The nodal values themselves would be wrong away from the vertices: the
  // test can tell the two apart.
  Eigen::VectorXd nodal = u;
  for (int cp = 0; cp < m.space.num_control_points(); ++cp)
    nodal.segment<3>(3 * cp) = quadratic(m.space.rest_positions[cp]);
  const Vec3 x(0.3, 0.2, 0.15);
  EXPECT_GT((evaluate_field(m, *locate_point(m.mesh, x), nodal) - quadratic(x)).norm(), 1e-3);
  std::cout << "largest error at 200 interior points: " << worst << "\n";
}

/// Two separate tets with faces in the plane x = 0 of areas 1/2 and 3.
TetMesh two_tets_on_a_wall() {
  TetMesh mesh;
  mesh.vertices = {Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 0, 0),
                   Vec3(0, 5, 0), Vec3(0, 7, 0), Vec3(0, 5, 3), Vec3(1, 5, 0)};
  mesh.tets = {{0, 1, 2, 3}, {4, 5, 6, 7}};
  for (Tet& t : mesh.tets)
    if (signed_volume(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]], mesh.vertices[t[3]]) < 0)
      std::swap(t[1], t[2]);
  return mesh;
}

class FaceLoad : public ::testing::TestWithParam<int> {};

TEST_P(FaceLoad, EachFaceNodeGetsTheIntegralOfItsBasisFunction) {
  // int_face B_I dA = A p! 2! / (p + 2)!: A/3 at each corner for p = 1, A/6
  // at each of the six face nodes (corners and edges alike) for p = 2; the
  // traction is F / (A_1 + A_2), every other node gets nothing.
  const int p = GetParam();
  const Model m = make_model(two_tets_on_a_wall(), p, MaterialSpec{}, {});
  LoadSpec load;
  load.box.min = Vec3(-1e-9, -1, -1);
  load.box.max = Vec3(1e-9, 10, 10);
  load.total_force = Vec3(3.5, -7, 1);
  const Eigen::VectorXd f = traction_load(m, boundary_faces(m.mesh), load, 0);
  const Vec3 t = load.total_force / 3.5;
  const double share = p == 1 ? 1.0 / 3 : 1.0 / 6;
  const std::array<double, 2> area = {0.5, 3.0};
  int loaded = 0;
  for (int e = 0; e < 2; ++e)
    for (int i = 0; i < m.space.nodes_per_element; ++i) {
      const int cp = m.space.nodes(e)[i];
      const bool on_wall = std::abs(m.space.rest_positions[cp].x()) < 1e-12;
      const Vec3 expected = on_wall ? Vec3(t * area[e] * share) : Vec3::Zero();
      loaded += on_wall;
      EXPECT_LT((f.segment<3>(3 * cp) - expected).norm(), 1e-14 * load.total_force.norm())
          << "tet " << e << " node " << i << ": " << f.segment<3>(3 * cp).transpose();
    }
  EXPECT_EQ(loaded, p == 1 ? 6 : 12);
}

INSTANTIATE_TEST_SUITE_P(Degrees, FaceLoad, ::testing::Values(1, 2));

}  // namespace
}  // namespace bbfem
