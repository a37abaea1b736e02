// Assembly into the fixed CSC pattern against a dense reference, DOF
// elimination, boundary faces and body forces.
#include <bbfem/fem/boundary.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/util/error.hpp>

#include <gtest/gtest.h>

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
      if (ref(free[a], free[b]) != 0) ASSERT_TRUE(coupled(free[a], free[b])) << a << ", " << b;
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
  region.regions.push_back({Box{Vec3::Zero(), Vec3::Ones()}, std::nullopt, 0.5, std::nullopt});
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

}  // namespace
}  // namespace bbfem
