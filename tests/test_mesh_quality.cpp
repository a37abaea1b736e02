// Mesh statistics of `bbfem info`: dihedral angles, radius ratio, counts,
// components, inverted and degenerate tets.
#include <bbfem/util/error.hpp>
#include <bbfem/mesh/mesh_quality.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

namespace bbfem {
namespace {

constexpr double kPi = 3.14159265358979323846;
const double kRegularDihedral = std::acos(1.0 / 3.0) * 180.0 / kPi;  // 70.528779...

TetMesh regular_tet() {
  TetMesh m;
  m.vertices = {Vec3(1, 1, 1), Vec3(1, -1, -1), Vec3(-1, 1, -1), Vec3(-1, -1, 1)};
  m.tets = {{0, 1, 2, 3}};
  if (tet_volume(m, 0) < 0) std::swap(m.tets[0][2], m.tets[0][3]);
  return m;
}

TEST(MeshQuality, RegularTetDihedralAnglesAre70Point53) {
  const TetMesh m = regular_tet();
  EXPECT_NEAR(kRegularDihedral, 70.5288, 1e-4);
  for (double a : dihedral_angles(m.vertices[0], m.vertices[1], m.vertices[2], m.vertices[3]))
    EXPECT_NEAR(a, kRegularDihedral, 1e-10);
  // The orientation does not matter.
  for (double a : dihedral_angles(m.vertices[1], m.vertices[0], m.vertices[2], m.vertices[3]))
    EXPECT_NEAR(a, kRegularDihedral, 1e-10);
}

TEST(MeshQuality, RegularTetRadiusRatioIsOne) {
  const TetMesh m = regular_tet();
  EXPECT_NEAR(radius_ratio(m.vertices[0], m.vertices[1], m.vertices[2], m.vertices[3]), 1.0, 1e-12);
  EXPECT_NEAR(radius_ratio(m.vertices[0], m.vertices[2], m.vertices[1], m.vertices[3]), 1.0, 1e-12);
  const MeshQuality q = mesh_quality(m);
  EXPECT_NEAR(q.min_radius_ratio, 1.0, 1e-12);
  EXPECT_EQ(q.radius_ratio_histogram.back(), 1);  // the last bin is closed: [0.9, 1]
  EXPECT_NEAR(q.min_dihedral, kRegularDihedral, 1e-10);
  EXPECT_NEAR(q.max_dihedral, kRegularDihedral, 1e-10);
  EXPECT_NEAR(q.volume, 8.0 / 3.0, 1e-12);  // the cube [-1,1]^3 less four corner tets of 4/3 each
  EXPECT_EQ(q.boundary_faces, 4);
  EXPECT_EQ(q.components, 1);
}

TEST(MeshQuality, CornerTetOfTheUnitCube) {
  // (0,0,0), e1, e2, e3: three right dihedral angles at the axes, three of
  // acos(1/sqrt(3)) = 54.74 degrees at the slanted edges.
  const Vec3 o(0, 0, 0), x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  const std::array<double, 6> a = dihedral_angles(o, x, y, z);
  const double slanted = std::acos(1 / std::sqrt(3.0)) * 180 / kPi;
  for (int e : {0, 1, 2}) EXPECT_NEAR(a[e], 90.0, 1e-12);       // ab, ac, ad: the axes
  for (int e : {3, 4, 5}) EXPECT_NEAR(a[e], slanted, 1e-12);     // bc, bd, cd
  // r_in = 1 / (3 + sqrt 3), r_circ = sqrt(3) / 2.
  EXPECT_NEAR(radius_ratio(o, x, y, z), 3 * (1 / (3 + std::sqrt(3.0))) / (std::sqrt(3.0) / 2), 1e-12);
}

TEST(MeshQuality, BoxMeshOfKuhnTets) {
  // Every Kuhn tet of a cube cell has dihedral angles of 45, 60 and 90 degrees.
  const TetMesh m = box_mesh(Vec3(2, 2, 2), {2, 2, 2});
  const MeshQuality q = mesh_quality(m);
  EXPECT_EQ(q.vertices, 27);
  EXPECT_EQ(q.tets, 48);
  EXPECT_EQ(q.boundary_faces, 6 * 4 * 2);  // 6 sides of 4 squares, 2 triangles each
  EXPECT_EQ(q.components, 1);
  EXPECT_NEAR(q.volume, 8.0, 1e-12);
  EXPECT_NEAR(q.min_dihedral, 45.0, 1e-10);
  EXPECT_NEAR(q.max_dihedral, 90.0, 1e-10);
  EXPECT_EQ(q.inverted, 0);
  EXPECT_EQ(q.degenerate, 0);
  EXPECT_TRUE(q.min.isApprox(Vec3(0, 0, 0)));
  EXPECT_TRUE(q.max.isApprox(Vec3(2, 2, 2)));
  EXPECT_NEAR(q.min_edge, 1.0, 1e-12);
  EXPECT_NEAR(q.max_edge, std::sqrt(3.0), 1e-12);
  // All Kuhn tets are congruent: one bin holds all 48.
  int total = std::accumulate(q.radius_ratio_histogram.begin(), q.radius_ratio_histogram.end(), 0);
  EXPECT_EQ(total, 48);
  EXPECT_EQ(*std::max_element(q.radius_ratio_histogram.begin(), q.radius_ratio_histogram.end()), 48);
  EXPECT_NEAR(q.min_radius_ratio, q.mean_radius_ratio, 1e-12);
  for (const Tet& t : m.tets)
    for (double a : dihedral_angles(m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]], m.vertices[t[3]])) {
      const bool known = std::abs(a - 45) < 1e-9 || std::abs(a - 60) < 1e-9 || std::abs(a - 90) < 1e-9;
      EXPECT_TRUE(known) << a;
    }
}

TEST(MeshQuality, TwoDisjointBoxesAreTwoComponents) {
  TetMesh a = box_mesh(Vec3(1, 1, 1), {2, 1, 1});
  const TetMesh b = box_mesh(Vec3(1, 1, 1), {1, 2, 1}, Vec3(3, 0, 0));
  const int offset = a.num_vertices();
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (Tet t : b.tets) {
    for (int& v : t) v += offset;
    a.tets.push_back(t);
  }
  EXPECT_EQ(connected_components(a), 2);
  const MeshQuality q = mesh_quality(a);
  EXPECT_EQ(q.components, 2);
  EXPECT_NEAR(q.volume, 2.0, 1e-12);
}

TEST(MeshQuality, BoxesTouchingAlongAnEdgeOnlyAreTwoComponents) {
  // Sharing vertices is not enough: components connect through faces.
  TetMesh a = box_mesh(Vec3(1, 1, 1), {1, 1, 1});
  const TetMesh b = box_mesh(Vec3(1, 1, 1), {1, 1, 1}, Vec3(1, 1, 0));
  const int offset = a.num_vertices();
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (Tet t : b.tets) {
    for (int& v : t) v += offset;
    a.tets.push_back(t);
  }
  // Glue the shared edge's vertices: (1,1,0) and (1,1,1) of a are b's origin corners.
  for (Tet& t : a.tets)
    for (int& v : t)
      if (v >= offset) {
        for (int w = 0; w < offset; ++w)
          if (a.vertices[w] == a.vertices[v]) v = w;
      }
  EXPECT_EQ(connected_components(a), 2);
  EXPECT_EQ(mesh_quality(a).unused_vertices, 2);
}

TEST(MeshQuality, CountsInvertedAndDegenerateTets) {
  TetMesh m = box_mesh(Vec3(1, 1, 1), {2, 2, 2});  // 48 tets
  std::swap(m.tets[3][0], m.tets[3][1]);          // inverted
  std::swap(m.tets[17][2], m.tets[17][3]);        // inverted
  // A sliver: four nearly coplanar points, positively oriented.
  const int s = m.num_vertices();
  m.vertices.push_back(Vec3(5, 0, 0));
  m.vertices.push_back(Vec3(6, 0, 0));
  m.vertices.push_back(Vec3(5, 1, 0));
  m.vertices.push_back(Vec3(6, 1, 1e-4));
  Tet sliver = {s, s + 1, s + 2, s + 3};
  if (signed_volume(m.vertices[s], m.vertices[s + 1], m.vertices[s + 2], m.vertices[s + 3]) < 0)
    std::swap(sliver[2], sliver[3]);
  m.tets.push_back(sliver);
  const MeshQuality q = mesh_quality(m);
  EXPECT_EQ(q.inverted, 2);
  EXPECT_EQ(q.degenerate, 1);
  EXPECT_EQ(q.components, 2);
  EXPECT_LT(q.min_dihedral, 0.1);
  EXPECT_GT(q.max_dihedral, 179.9);
  EXPECT_NEAR(q.volume, 1.0 - 4 * (1.0 / 48) + 1e-4 / 6, 1e-12);  // two tets count negative
  // The radius ratio of an inverted tet is that of its mirror image.
  EXPECT_EQ(q.radius_ratio_histogram[0], 1);  // the sliver alone
}

TEST(MeshQuality, FlatTetHasZeroRadiusRatio) {
  EXPECT_EQ(radius_ratio(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0)), 0.0);
  EXPECT_EQ(radius_ratio(Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 1)), 0.0);
}

TEST(MeshQuality, RejectsIndicesOutOfRange) {
  TetMesh m = regular_tet();
  m.tets[0][2] = 7;
  EXPECT_THROW(mesh_quality(m), InputError);
  EXPECT_THROW(mesh_quality(TetMesh{}), InputError);
}

TEST(MeshQuality, PrintsOneLinePerStatistic) {
  std::ostringstream out;
  print_mesh_quality(mesh_quality(box_mesh(Vec3(1, 1, 1), {1, 1, 1})), out);
  const std::string s = out.str();
  for (const char* key : {"vertices: 8\n", "tets: 6\n", "boundary faces: 12\n", "connected components: 1\n",
                          "dihedral angle (degrees): min 45.00, max 90.00\n", "inverted tets: 0\n",
                          "radius ratio histogram:\n"})
    EXPECT_NE(s.find(key), std::string::npos) << key << " in\n" << s;
}

}  // namespace
}  // namespace bbfem
