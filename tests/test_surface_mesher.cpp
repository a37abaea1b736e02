// Surface meshing with CGAL Mesh_3 (lib/surface_mesher.hpp): the surface
// checks and their messages, the mesh's validity and volume, determinism,
// the file formats, the cache, and the elephant of CGAL's sample data.
//
// Compiled in every build; the tests that need the mesher skip when the
// build has no CGAL (surface_meshing_available() is false).
#include "test_support.hpp"
#include <bbfem/util/error.hpp>
#include <bbfem/mesh/mesh_io.hpp>
#include <bbfem/mesh/mesh_quality.hpp>
#include <bbfem/scene/scene.hpp>
#include <bbfem/meshing/surface_mesher.hpp>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace bbfem {
namespace {

namespace fs = std::filesystem;
using Triangle = std::array<int, 3>;

struct Surface {
  std::vector<Vec3> points;
  std::vector<std::vector<int>> faces;
};

#define REQUIRE_MESHER()                                                         \
  do {                                                                           \
    if (!surface_meshing_available()) GTEST_SKIP() << "this build has no CGAL"; \
  } while (0)

// A fresh folder per test, removed at the end.
class SurfaceMesher : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = bbfem_test::scratch_dir("surface");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// The unit cube [0, 1]^3 scaled, as 12 outward triangles whose vertices
// first appear in the order 0..7, so that every format's reader (STL ones
// number points by first use) gives the same soup.
Surface cube(double size = 1, Vec3 origin = Vec3::Zero()) {
  Surface s;
  for (int k = 0; k < 8; ++k) s.points.push_back(origin + size * Vec3(k & 1, (k >> 1) & 1, (k >> 2) & 1));
  // Quads, counterclockwise seen from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {0, 1, 5, 4}, {0, 4, 6, 2}, {7, 5, 1, 3}, {7, 3, 2, 6}, {7, 6, 4, 5}};
  for (const auto& q : quads) {
    s.faces.push_back({q[0], q[1], q[2]});
    s.faces.push_back({q[0], q[2], q[3]});
  }
  return s;
}

// Renumbers points by first appearance in the faces.
Surface by_first_use(const Surface& in) {
  Surface out;
  std::vector<int> id(in.points.size(), -1);
  for (const auto& f : in.faces) {
    std::vector<int> g;
    for (int v : f) {
      if (id[v] < 0) {
        id[v] = static_cast<int>(out.points.size());
        out.points.push_back(in.points[v]);
      }
      g.push_back(id[v]);
    }
    out.faces.push_back(g);
  }
  return out;
}

// An icosphere: the icosahedron with each triangle split `levels` times,
// projected onto the sphere of radius r.
Surface icosphere(int levels, double r = 1) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  Surface s;
  s.points = {Vec3(-1, t, 0), Vec3(1, t, 0),  Vec3(-1, -t, 0), Vec3(1, -t, 0), Vec3(0, -1, t), Vec3(0, 1, t),
              Vec3(0, -1, -t), Vec3(0, 1, -t), Vec3(t, 0, -1),  Vec3(t, 0, 1),  Vec3(-t, 0, -1), Vec3(-t, 0, 1)};
  std::vector<Triangle> tri = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                               {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                               {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::vector<Triangle> next;
    std::map<std::pair<int, int>, int> mid;
    auto middle = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      s.points.push_back((s.points[a] + s.points[b]) / 2);
      return mid[key] = static_cast<int>(s.points.size()) - 1;
    };
    for (const Triangle& f : tri) {
      const int ab = middle(f[0], f[1]), bc = middle(f[1], f[2]), ca = middle(f[2], f[0]);
      next.push_back({f[0], ab, ca});
      next.push_back({f[1], bc, ab});
      next.push_back({f[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    tri = next;
  }
  for (Vec3& p : s.points) p = r * p.normalized();
  for (const Triangle& f : tri) s.faces.push_back({f[0], f[1], f[2]});
  return s;
}

// Enclosed volume by the divergence theorem.
double enclosed_volume(const Surface& s) {
  double v = 0;
  for (const auto& f : s.faces)
    for (std::size_t k = 1; k + 1 < f.size(); ++k)
      v += s.points[f[0]].dot(s.points[f[k]].cross(s.points[f[k + 1]])) / 6;
  return v;
}

void write_off(const Surface& s, const std::string& path) {
  std::ofstream out(path);
  out.precision(17);
  out << "OFF\n" << s.points.size() << " " << s.faces.size() << " 0\n";
  for (const Vec3& p : s.points) out << p.x() << " " << p.y() << " " << p.z() << "\n";
  for (const auto& f : s.faces) {
    out << f.size();
    for (int v : f) out << " " << v;
    out << "\n";
  }
}

void write_obj(const Surface& s, const std::string& path) {
  std::ofstream out(path);
  out.precision(17);
  out << "# cube\n";
  for (const Vec3& p : s.points) out << "v " << p.x() << " " << p.y() << " " << p.z() << "\n";
  for (const auto& f : s.faces) {
    out << "f";
    for (int v : f) out << " " << v + 1;
    out << "\n";
  }
}

Vec3 normal(const Surface& s, const std::vector<int>& f) {
  return (s.points[f[1]] - s.points[f[0]]).cross(s.points[f[2]] - s.points[f[0]]).normalized();
}

void write_ascii_stl(const Surface& s, const std::string& path) {
  std::ofstream out(path);
  out.precision(9);
  out << "solid cube\n";
  for (const auto& f : s.faces) {
    const Vec3 n = normal(s, f);
    out << "  facet normal " << n.x() << " " << n.y() << " " << n.z() << "\n    outer loop\n";
    for (int v : f) out << "      vertex " << s.points[v].x() << " " << s.points[v].y() << " " << s.points[v].z() << "\n";
    out << "    endloop\n  endfacet\n";
  }
  out << "endsolid cube\n";
}

void write_binary_stl(const Surface& s, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  char header[80] = {};
  std::strncpy(header, "binary STL of a cube, written by test_surface_mesher", sizeof header - 1);
  out.write(header, 80);
  const std::uint32_t n = static_cast<std::uint32_t>(s.faces.size());
  out.write(reinterpret_cast<const char*>(&n), 4);
  auto put = [&](const Vec3& x) {
    for (int c = 0; c < 3; ++c) {
      const float f = static_cast<float>(x[c]);
      out.write(reinterpret_cast<const char*>(&f), 4);
    }
  };
  for (const auto& f : s.faces) {
    put(normal(s, f));
    for (int v : f) put(s.points[v]);
    const std::uint16_t attributes = 0;
    out.write(reinterpret_cast<const char*>(&attributes), 2);
  }
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

bool same_mesh(const TetMesh& a, const TetMesh& b) { return a.vertices == b.vertices && a.tets == b.tets; }

SurfaceMeshOptions coarse(double cell_size) {
  SurfaceMeshOptions o;
  o.cell_size = cell_size;
  return o;
}

// ---------------------------------------------------------------- CGAL-free

TEST(SurfaceMesherKey, Fnv1a64KnownValues) {
  EXPECT_EQ(fnv1a64("", 0), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a64("a", 1), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(fnv1a64("foobar", 6), 0x85944171f73967e8ull);
  // Continuing a hash is hashing the concatenation.
  EXPECT_EQ(fnv1a64("bar", 3, fnv1a64("foo", 3)), fnv1a64("foobar", 6));
  EXPECT_EQ(surface_mesh_key_hex(0xaf63dc4c8601ec8cull), "af63dc4c8601ec8c");
  EXPECT_EQ(surface_mesh_key_hex(1), "0000000000000001");
}

TEST_F(SurfaceMesher, KeyDependsOnBytesAndEveryOption) {
  write_off(cube(), path("a.off"));
  write_off(cube(2), path("b.off"));
  const SurfaceMeshOptions o = coarse(0.3);
  const std::uint64_t k = surface_mesh_key(path("a.off"), o);
  EXPECT_EQ(k, surface_mesh_key(path("a.off"), o));
  EXPECT_NE(k, surface_mesh_key(path("b.off"), o));
  std::vector<SurfaceMeshOptions> changed(13, o);
  changed[0].cell_size = 0.31;
  changed[1].facet_size = 0.2;
  changed[2].facet_distance = 0.01;
  changed[3].facet_angle = 20;
  changed[4].cell_radius_edge_ratio = 2.5;
  changed[5].feature_angle = 60;
  changed[6].edge_size = 0.1;
  changed[7].seed = 1;
  changed[8].odt = true;
  changed[9].lloyd = true;
  changed[10].perturb = false;
  changed[11].exude = false;
  changed[12].sliver_bound = 5;
  for (std::size_t i = 0; i < changed.size(); ++i)
    EXPECT_NE(k, surface_mesh_key(path("a.off"), changed[i])) << "option " << i;
  EXPECT_NE(error_of([&] { surface_mesh_key(path("missing.off"), o); }).find("cannot open"), std::string::npos);
}

TEST(SurfaceMesherOptions, ChecksAndDefaults) {
  EXPECT_NO_THROW(check_surface_mesh_options(SurfaceMeshOptions{}, "s"));
  SurfaceMeshOptions o;
  o.cell_size = -1;
  EXPECT_THROW(check_surface_mesh_options(o, "s"), InputError);
  o = {};
  o.facet_angle = 31;
  EXPECT_THROW(check_surface_mesh_options(o, "s"), InputError);
  o = {};
  o.odt = o.lloyd = true;
  EXPECT_THROW(check_surface_mesh_options(o, "s"), InputError);
  o = {};
  o.cell_radius_edge_ratio = 1.5;
  EXPECT_THROW(check_surface_mesh_options(o, "s"), InputError);

  const SurfaceMeshOptions r = resolve_surface_mesh_options(SurfaceMeshOptions{}, 3.0);
  EXPECT_DOUBLE_EQ(r.cell_size, 0.2);
  EXPECT_DOUBLE_EQ(r.facet_size, 0.2);
  EXPECT_DOUBLE_EQ(r.facet_distance, 0.02);
  EXPECT_DOUBLE_EQ(r.edge_size, 0.2);
  SurfaceMeshOptions given;
  given.cell_size = 1;
  given.facet_distance = 0.5;
  const SurfaceMeshOptions g = resolve_surface_mesh_options(given, 3.0);
  EXPECT_DOUBLE_EQ(g.cell_size, 1);
  EXPECT_DOUBLE_EQ(g.facet_size, 1);
  EXPECT_DOUBLE_EQ(g.facet_distance, 0.5);
}

TEST_F(SurfaceMesher, WithoutCgalSaysHowToGetIt) {
  if (surface_meshing_available()) GTEST_SKIP() << "this build has CGAL";
  write_off(cube(), path("c.off"));
  const std::string e = error_of([&] { mesh_surface(path("c.off"), coarse(0.3)); });
  EXPECT_NE(e.find("this build has no CGAL (configure with -DBBFEM_WITH_CGAL=ON)"), std::string::npos) << e;
  EXPECT_NE(e.find(path("c.off")), std::string::npos) << e;
  EXPECT_EQ(surface_mesher_version(), "none");
}

// ------------------------------------------------------------ the checks

TEST_F(SurfaceMesher, ClosedCubePassesTheChecks) {
  REQUIRE_MESHER();
  write_off(cube(2), path("cube.off"));
  const SurfaceInfo s = check_surface(path("cube.off"));
  EXPECT_EQ(s.vertices, 8);
  EXPECT_EQ(s.faces, 12);
  EXPECT_EQ(s.components, 1);
  EXPECT_NEAR(s.volume, 8, 1e-12);
  EXPECT_NEAR(s.area, 24, 1e-12);
  EXPECT_FALSE(s.reoriented);
  EXPECT_TRUE(s.max.isApprox(Vec3(2, 2, 2)));
}

TEST_F(SurfaceMesher, InwardCubeIsReversed) {
  REQUIRE_MESHER();
  Surface c = cube();
  for (auto& f : c.faces) std::swap(f[1], f[2]);
  write_off(c, path("inward.off"));
  const SurfaceInfo s = check_surface(path("inward.off"));
  EXPECT_TRUE(s.reoriented);
  EXPECT_NEAR(s.volume, 1, 1e-12);
}

TEST_F(SurfaceMesher, OpenSurfaceFailsNamingTheBorderEdges) {
  REQUIRE_MESHER();
  Surface c = cube();
  c.faces.erase(c.faces.begin(), c.faces.begin() + 2);  // the square z = 0
  write_off(c, path("open.off"));
  const std::string expected = path("open.off") + ": the surface is not closed (4 border edges)";
  EXPECT_EQ(error_of([&] { check_surface(path("open.off")); }), expected);
  EXPECT_EQ(error_of([&] { mesh_surface(path("open.off"), coarse(0.3)); }), expected);
  c.faces.erase(c.faces.begin());  // one triangle more: 4 - 1 + 2 = 5 border edges
  write_off(c, path("open5.off"));
  EXPECT_EQ(error_of([&] { check_surface(path("open5.off")); }),
            path("open5.off") + ": the surface is not closed (5 border edges)");
}

TEST_F(SurfaceMesher, SelfIntersectingSurfaceFailsNamingThePairs) {
  REQUIRE_MESHER();
  // Two interpenetrating boxes in one file.
  Surface a = cube(1), b = cube(1, Vec3(0.5, 0.4, 0.3));
  for (auto f : b.faces) {
    for (int& v : f) v += 8;
    a.faces.push_back(f);
  }
  a.points.insert(a.points.end(), b.points.begin(), b.points.end());
  write_off(a, path("two_boxes.off"));
  const std::string e = error_of([&] { mesh_surface(path("two_boxes.off"), coarse(0.3)); });
  std::smatch m;
  ASSERT_TRUE(std::regex_match(e, m, std::regex(".*two_boxes\\.off: the surface self-intersects \\((\\d+) pairs of faces\\)")))
      << e;
  EXPECT_GT(std::stoi(m[1]), 0);
  // Two disjoint boxes are fine: two components.
  Surface c = cube(1), d = cube(1, Vec3(2, 0, 0));
  for (auto f : d.faces) {
    for (int& v : f) v += 8;
    c.faces.push_back(f);
  }
  c.points.insert(c.points.end(), d.points.begin(), d.points.end());
  write_off(c, path("apart.off"));
  const SurfaceInfo s = check_surface(path("apart.off"));
  EXPECT_EQ(s.components, 2);
  EXPECT_NEAR(s.volume, 2, 1e-12);
}

TEST_F(SurfaceMesher, InconsistentOrientationFailsNamingTheFaces) {
  REQUIRE_MESHER();
  Surface c = cube();
  std::swap(c.faces[5][1], c.faces[5][2]);
  write_off(c, path("flipped.off"));
  EXPECT_EQ(error_of([&] { check_surface(path("flipped.off")); }),
            path("flipped.off") + ": the surface is not consistently oriented (1 face points against its neighbours)");
  std::swap(c.faces[7][1], c.faces[7][2]);
  std::swap(c.faces[8][1], c.faces[8][2]);
  write_off(c, path("flipped3.off"));
  EXPECT_EQ(error_of([&] { check_surface(path("flipped3.off")); }),
            path("flipped3.off") +
                ": the surface is not consistently oriented (3 faces point against their neighbours)");
}

TEST_F(SurfaceMesher, OtherBadSurfaces) {
  REQUIRE_MESHER();
  Surface quads = cube();
  quads.faces.clear();
  quads.faces = {{0, 2, 3, 1}, {0, 1, 5, 4}, {0, 4, 6, 2}, {7, 5, 1, 3}, {7, 3, 2, 6}, {7, 6, 4, 5}};
  write_off(quads, path("quads.off"));
  EXPECT_EQ(error_of([&] { check_surface(path("quads.off")); }),
            path("quads.off") + ": the surface is not triangulated (6 faces have other than 3 vertices)");

  Surface fin = cube();  // a fin: a third face on the edge 0-1
  fin.points.push_back(Vec3(0.5, -1, -1));
  fin.faces.push_back({0, 1, 8});
  write_off(fin, path("fin.off"));
  EXPECT_EQ(error_of([&] { check_surface(path("fin.off")); }),
            path("fin.off") + ": the surface is not manifold (1 edge is shared by more than two faces)");

  std::ofstream(path("empty.off")) << "OFF\n0 0 0\n";
  EXPECT_EQ(error_of([&] { check_surface(path("empty.off")); }), path("empty.off") + ": the surface has no faces");
  std::ofstream(path("junk.off")) << "OFF\n3 1 0\n0 0 0\n1 0\n";
  EXPECT_NE(error_of([&] { check_surface(path("junk.off")); }).find("cannot read the surface"), std::string::npos);
  EXPECT_EQ(error_of([&] { check_surface(path("nothing.off")); }), path("nothing.off") + ": cannot open the surface file");
  std::ofstream(path("a.ply")) << "ply\n";
  EXPECT_EQ(error_of([&] { check_surface(path("a.ply")); }),
            path("a.ply") + ": unsupported surface format '.ply' (expected .off, .obj or .stl)");
}

TEST_F(SurfaceMesher, DuplicatePointsAreMerged) {
  REQUIRE_MESHER();
  // Each face with points of its own, as some exporters write.
  const Surface c = cube();
  Surface soup;
  for (const auto& f : c.faces) {
    std::vector<int> g;
    for (int v : f) {
      g.push_back(static_cast<int>(soup.points.size()));
      soup.points.push_back(c.points[v]);
    }
    soup.faces.push_back(g);
  }
  write_off(soup, path("soup.off"));
  const SurfaceInfo s = check_surface(path("soup.off"));
  EXPECT_EQ(s.vertices, 8);
  EXPECT_EQ(s.merged_points, 36 - 8);
  EXPECT_NEAR(s.volume, 1, 1e-12);
}

// ------------------------------------------------------------ meshing

void expect_good_mesh(const TetMesh& mesh, double surface_volume, double tolerance) {
  EXPECT_NO_THROW(validate_mesh(mesh, "mesh"));
  const MeshQuality q = mesh_quality(mesh);
  EXPECT_EQ(q.inverted, 0);
  EXPECT_EQ(q.unused_vertices, 0);
  EXPECT_EQ(q.nonmanifold_faces, 0);
  EXPECT_NEAR(q.volume, surface_volume, tolerance * surface_volume);
  EXPECT_GT(q.min_dihedral, 0.5);
  EXPECT_LT(q.max_dihedral, 179.5);
  std::cout << "  " << q.tets << " tets, " << q.vertices << " vertices, volume " << q.volume << " (error "
            << 100 * (q.volume - surface_volume) / surface_volume << " %), dihedral angles " << q.min_dihedral
            << " .. " << q.max_dihedral << " degrees, min radius ratio " << q.min_radius_ratio << "\n";
}

TEST_F(SurfaceMesher, CubeMeshIsValidAndKeepsTheVolume) {
  REQUIRE_MESHER();
  write_off(cube(), path("cube.off"));
  SurfaceMeshReport report;
  SurfaceMeshOptions o = coarse(0.2);
  o.feature_angle = 60;  // keep the cube's edges
  const TetMesh mesh = mesh_surface(path("cube.off"), o, &report);
  expect_good_mesh(mesh, 1.0, 0.02);
  // The cube's edges are sharp features, kept exactly: the volume is exact.
  EXPECT_NEAR(mesh_quality(mesh).volume, 1.0, 1e-9);
  EXPECT_GT(report.feature_edges, 12);
  // Without feature detection (the default) the edges are cut a little.
  SurfaceMeshReport smooth;
  const TetMesh rounded = mesh_surface(path("cube.off"), coarse(0.2), &smooth);
  EXPECT_EQ(smooth.feature_edges, 0);
  expect_good_mesh(rounded, 1.0, 0.05);
  EXPECT_DOUBLE_EQ(report.options.cell_size, 0.2);
  EXPECT_DOUBLE_EQ(report.options.facet_distance, 0.02);
  EXPECT_NEAR(report.surface.volume, 1.0, 1e-12);
  for (const Vec3& x : mesh.vertices) {
    EXPECT_GE(x.minCoeff(), -1e-12);
    EXPECT_LE(x.maxCoeff(), 1 + 1e-12);
  }
}

TEST_F(SurfaceMesher, SphereMeshKeepsTheVolume) {
  REQUIRE_MESHER();
  const Surface s = icosphere(3);
  write_off(s, path("sphere.off"));
  const double v = enclosed_volume(s);
  EXPECT_NEAR(v, 4 * 3.14159265358979 / 3, 0.03 * v);  // the polyhedron is a little smaller
  SurfaceMeshOptions o = coarse(0.25);
  o.facet_distance = 0.008;  // the default, cell_size / 10, loses about 3.5 %
  expect_good_mesh(mesh_surface(path("sphere.off"), o), v, 0.02);
  o.odt = true;  // and with global optimisation
  expect_good_mesh(mesh_surface(path("sphere.off"), o), v, 0.02);
}

TEST_F(SurfaceMesher, SameSeedGivesTheSameMesh) {
  REQUIRE_MESHER();
  write_off(icosphere(2), path("sphere.off"));
  SurfaceMeshOptions o = coarse(0.3);
  o.seed = 7;
  const TetMesh a = mesh_surface(path("sphere.off"), o);
  const TetMesh b = mesh_surface(path("sphere.off"), o);
  EXPECT_TRUE(same_mesh(a, b));
  // Bit-identical files too.
  write_mesh(a, path("a.mesh"));
  write_mesh(b, path("b.mesh"));
  std::ifstream fa(path("a.mesh")), fb(path("b.mesh"));
  std::stringstream sa, sb;
  sa << fa.rdbuf();
  sb << fb.rdbuf();
  EXPECT_EQ(sa.str(), sb.str());
  // And the seed matters: another seed places the refinement points
  // elsewhere, so "same seed, same mesh" is not met by a seed-blind mesher.
  SurfaceMeshOptions other = o;
  other.seed = 8;
  EXPECT_FALSE(same_mesh(a, mesh_surface(path("sphere.off"), other)));
  // Each optimisation on its own is deterministic as well.
  SurfaceMeshOptions lloyd = o;
  lloyd.lloyd = true;
  EXPECT_TRUE(same_mesh(mesh_surface(path("sphere.off"), lloyd), mesh_surface(path("sphere.off"), lloyd)));
}

TEST_F(SurfaceMesher, OffObjAndStlOfOneCubeReadAndMeshTheSame) {
  REQUIRE_MESHER();
  const Surface c = by_first_use(cube(1, Vec3(0.5, -0.25, 2)));
  write_off(c, path("cube.off"));
  write_obj(c, path("cube.obj"));
  write_ascii_stl(c, path("cube.stl"));
  write_binary_stl(c, path("cube_binary.STL"));  // and an upper-case extension
  {
    std::ifstream in(path("cube_binary.STL"), std::ios::binary);
    std::string head(5, ' ');
    in.read(&head[0], 5);
    ASSERT_NE(head, "solid");  // really binary
  }
  const TetMesh reference = mesh_surface(path("cube.off"), coarse(0.3));
  for (const char* name : {"cube.obj", "cube.stl", "cube_binary.STL"}) {
    SCOPED_TRACE(name);
    const SurfaceInfo s = check_surface(path(name));
    EXPECT_EQ(s.vertices, 8);
    EXPECT_EQ(s.faces, 12);
    EXPECT_EQ(s.merged_points, 0);
    EXPECT_NEAR(s.volume, 1, 1e-12);
    EXPECT_TRUE(s.min.isApprox(Vec3(0.5, -0.25, 2)));
    EXPECT_TRUE(same_mesh(mesh_surface(path(name), coarse(0.3)), reference));
  }
}

TEST_F(SurfaceMesher, CacheReusesTheMesh) {
  REQUIRE_MESHER();
  write_off(cube(), path("cube.off"));
  const std::string cache = path("out/mesh-cache");
  std::ostringstream log1, log2, log3;
  const CachedSurfaceMesh first = mesh_surface_cached(path("cube.off"), coarse(0.3), cache, &log1);
  EXPECT_FALSE(first.from_cache);
  EXPECT_TRUE(fs::exists(first.cache_file));
  EXPECT_EQ(fs::path(first.cache_file).parent_path(), fs::path(cache));
  EXPECT_EQ(fs::path(first.cache_file).filename().string(),
            surface_mesh_key_hex(surface_mesh_key(path("cube.off"), coarse(0.3))) + ".mesh");
  EXPECT_NE(log1.str().find("meshing " + path("cube.off") + " (cached as " + first.cache_file + ")"),
            std::string::npos)
      << log1.str();
  const CachedSurfaceMesh second = mesh_surface_cached(path("cube.off"), coarse(0.3), cache, &log2);
  EXPECT_TRUE(second.from_cache);
  EXPECT_TRUE(same_mesh(first.mesh, second.mesh));  // 17 digits: bit-identical
  EXPECT_NE(log2.str().find("using cached mesh " + first.cache_file), std::string::npos) << log2.str();
  // Other options, another entry.
  const CachedSurfaceMesh third = mesh_surface_cached(path("cube.off"), coarse(0.25), cache, &log3);
  EXPECT_FALSE(third.from_cache);
  EXPECT_NE(third.cache_file, first.cache_file);
  // A damaged entry is meshed again and replaced.
  std::ofstream(first.cache_file) << "MeshVersionFormatted 2\nDimension 3\nVertices\n";
  std::ostringstream log4;
  const CachedSurfaceMesh again = mesh_surface_cached(path("cube.off"), coarse(0.3), cache, &log4);
  EXPECT_FALSE(again.from_cache);
  EXPECT_TRUE(same_mesh(again.mesh, first.mesh));
  EXPECT_NE(log4.str().find("ignoring unreadable cached mesh"), std::string::npos) << log4.str();
  // No cache folder: no file.
  const CachedSurfaceMesh none = mesh_surface_cached(path("cube.off"), coarse(0.3), "", nullptr);
  EXPECT_TRUE(none.cache_file.empty());
}

// ------------------------------------------------------------ the elephant

// CGAL's sample data (Debian: libcgal-demo's data.tar.gz), extracted at test
// time into the build folder by tests/extract_cgal_data.sh. Left there on
// purpose: build/cgal-data is a shared read-only cache (the elephant example
// reads it too), and the script is idempotent and safe to run concurrently;
// no test writes its results there.
std::string cgal_sample(const std::string& name) {
  const std::string dest = std::string(BBFEM_BIN_DIR) + "/../cgal-data";
  const std::string command =
      "sh '" + std::string(BBFEM_SOURCE_DIR) + "/tests/extract_cgal_data.sh' '" + dest + "' >/dev/null 2>&1";
  if (std::system(command.c_str()) != 0) return "";
  const std::string file = dest + "/" + name;
  return fs::exists(file) ? file : "";
}

TEST(SurfaceMesherElephant, MeshesWithinTheTetBudget) {
  REQUIRE_MESHER();
  const std::string elephant = cgal_sample("elephant.off");
  if (elephant.empty())
    GTEST_SKIP() << "CGAL's sample data is not available (install libcgal-demo for "
                    "/usr/share/doc/libcgal-dev/data.tar.gz)";
  const SurfaceInfo s = check_surface(elephant);
  EXPECT_EQ(s.components, 1);
  // The options of the example scene.
  const Scene scene = load_scene(std::string(BBFEM_SOURCE_DIR) + "/examples/elephant/elephant.json");
  ASSERT_EQ(scene.mesh.kind, MeshSpec::Kind::surface);
  SurfaceMeshOptions o;
  o.cell_size = scene.mesh.cell_size;
  o.facet_size = scene.mesh.facet_size;
  o.facet_distance = scene.mesh.facet_distance;
  o.seed = static_cast<unsigned>(scene.mesh.seed);
  SurfaceMeshReport report;
  const TetMesh mesh = mesh_surface(elephant, o, &report);
  // Measured -4.45 % (the facet distance cuts the trunk's and ears' thin
  // parts); bound 6 %.
  expect_good_mesh(mesh, s.volume, 0.06);
  EXPECT_GE(mesh.num_tets(), 800);
  EXPECT_LE(mesh.num_tets(), 2500);
  EXPECT_EQ(mesh_quality(mesh).components, 1);
  std::cout << "  seconds: check " << report.seconds_check << ", refine " << report.seconds_refine
            << ", optimize " << report.seconds_optimize << "\n";
}

}  // namespace
}  // namespace bbfem
