// The mesh readers and writers: exact round trips, atomic writes, the same
// box read from every format, the valid files of tests/data/good and the
// malformed corpus of tests/data/malformed, each with the one-line
// "<file>:<line>: ..." message it must produce, and every truncation and
// byte change of a valid file failing cleanly.
#include "test_support.hpp"
#include <bbfem/mesh/mesh_io.hpp>

#include <bbfem/bb/bb_space.hpp>
#include <bbfem/io/vtu_writer.hpp>

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace {

namespace fs = std::filesystem;
using bbfem::TetMesh;
using bbfem::Tet;
using bbfem::Vec3;

const fs::path kDataDir = BBFEM_TEST_DATA_DIR;

// The message of the std::runtime_error that f() throws; a test failure if
// it throws none.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no std::runtime_error was thrown";
  return {};
}

TetMesh read_text(const std::string& text, const std::string& source = "test.mesh") {
  std::istringstream in(text);
  return bbfem::read_medit(in, source);
}

TetMesh read_gmsh_text(const std::string& text, std::vector<std::string>* warnings = nullptr,
                       const std::string& source = "test.msh") {
  std::istringstream in(text);
  return bbfem::read_gmsh(in, source, warnings);
}

TetMesh read_vtu_text(const std::string& text, std::vector<std::string>* warnings = nullptr,
                      const std::string& source = "test.vtu") {
  std::istringstream in(text);
  return bbfem::read_vtu_mesh(in, source, warnings);
}

TetMesh read_tetgen_text(const std::string& node, const std::string& ele,
                         std::vector<std::string>* warnings = nullptr) {
  std::istringstream node_in(node), ele_in(ele);
  return bbfem::read_tetgen(node_in, ele_in, "test.node", "test.ele", warnings);
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

std::string to_crlf(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '\n' && (out.empty() || out.back() != '\r')) out += '\r';
    out += c;
  }
  return out;
}

// Equal to the last bit: == alone would take -0.0 for 0.0.
void expect_identical(const TetMesh& expected, const TetMesh& actual) {
  ASSERT_EQ(expected.num_vertices(), actual.num_vertices());
  ASSERT_EQ(expected.num_tets(), actual.num_tets());
  for (int i = 0; i < expected.num_vertices(); ++i)
    EXPECT_EQ(0, std::memcmp(expected.vertices[i].data(), actual.vertices[i].data(), 3 * sizeof(double)))
        << "vertex " << i << ": " << expected.vertices[i].transpose() << " vs "
        << actual.vertices[i].transpose();
  EXPECT_EQ(expected.tets, actual.tets);
}

// The files of `dir` whose extension is one of `extensions`, sorted.
std::vector<std::string> files_in(const fs::path& dir, const std::set<std::string>& extensions) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir))
    if (extensions.count(entry.path().extension().string()))
      names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// An empty folder of its own for one test, removed with its content after.
class TempDir {
 public:
  TempDir() {
    path_ = bbfem_test::scratch_dir("mesh_io");
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }
  std::vector<std::string> files() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(path_))
      names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }

 private:
  fs::path path_;
};

TetMesh the_box() { return bbfem::box_mesh(Vec3(1, 0.5, 0.25), {3, 2, 2}); }

TetMesh unit_tet() {
  TetMesh mesh;
  mesh.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  mesh.tets = {{0, 1, 2, 3}};
  return mesh;
}

// ------------------------------------------------------------ test-local writers

std::string num(double x) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x, std::chars_format::general, 17);
  return std::string(buffer, result.ptr);
}

std::string coordinates(const Vec3& x) { return num(x[0]) + " " + num(x[1]) + " " + num(x[2]); }

// Gmsh 2.2: nodes tagged 1..n, a boundary triangle and a point before the tets.
std::string msh22_text(const TetMesh& mesh) {
  std::string s = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n" + std::to_string(mesh.num_vertices()) + "\n";
  for (int i = 0; i < mesh.num_vertices(); ++i)
    s += std::to_string(i + 1) + " " + coordinates(mesh.vertices[i]) + "\n";
  s += "$EndNodes\n$Elements\n" + std::to_string(mesh.num_tets() + 2) + "\n";
  const Tet& t0 = mesh.tets[0];
  s += "1 15 2 0 1 " + std::to_string(t0[0] + 1) + "\n";
  s += "2 2 2 0 1 " + std::to_string(t0[0] + 1) + " " + std::to_string(t0[1] + 1) + " " +
       std::to_string(t0[2] + 1) + "\n";
  for (int t = 0; t < mesh.num_tets(); ++t) {
    s += std::to_string(t + 3) + " 4 2 1 1";
    for (const int v : mesh.tets[t]) s += " " + std::to_string(v + 1);
    s += "\n";
  }
  return s + "$EndElements\n";
}

// Gmsh 4.1: sparse node tags that decrease through the file, in two entity
// blocks (the first parametric), and a block of triangles before the tets.
long long sparse_tag(int i) { return 100000 - 7LL * i; }

std::string msh41_text(const TetMesh& mesh) {
  const int n = mesh.num_vertices(), half = n / 2;
  std::string s = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n2 " + std::to_string(n) + " " +
                  std::to_string(sparse_tag(n - 1)) + " " + std::to_string(sparse_tag(0)) + "\n";
  s += "2 1 1 " + std::to_string(half) + "\n";
  for (int i = 0; i < half; ++i) s += std::to_string(sparse_tag(i)) + "\n";
  for (int i = 0; i < half; ++i) s += coordinates(mesh.vertices[i]) + " 0.5 0.25\n";
  s += "3 1 0 " + std::to_string(n - half) + "\n";
  for (int i = half; i < n; ++i) s += std::to_string(sparse_tag(i)) + "\n";
  for (int i = half; i < n; ++i) s += coordinates(mesh.vertices[i]) + "\n";
  s += "$EndNodes\n$Elements\n2 " + std::to_string(mesh.num_tets() + 1) + " 1 " +
       std::to_string(mesh.num_tets() + 1) + "\n2 1 2 1\n1";
  for (int c = 0; c < 3; ++c) s += " " + std::to_string(sparse_tag(mesh.tets[0][c]));
  s += "\n3 1 4 " + std::to_string(mesh.num_tets()) + "\n";
  for (int t = 0; t < mesh.num_tets(); ++t) {
    s += std::to_string(t + 2);
    for (const int v : mesh.tets[t]) s += " " + std::to_string(sparse_tag(v));
    s += "\n";
  }
  return s + "$EndElements\n";
}

// TetGen numbered from `base`, with an attribute and boundary markers.
std::pair<std::string, std::string> tetgen_texts(const TetMesh& mesh, int base) {
  std::string node = "# test-local writer\n" + std::to_string(mesh.num_vertices()) + " 3 1 1\n";
  for (int i = 0; i < mesh.num_vertices(); ++i)
    node += std::to_string(i + base) + " " + coordinates(mesh.vertices[i]) + " 0.5 " +
            std::to_string(i % 2) + "\n";
  std::string ele = std::to_string(mesh.num_tets()) + " 4 1\n";
  for (int t = 0; t < mesh.num_tets(); ++t) {
    ele += std::to_string(t + base);
    for (const int v : mesh.tets[t]) ele += " " + std::to_string(v + base);
    ele += " 1\n";
  }
  return {node, ele};
}

std::string medit_text(const TetMesh& mesh) {
  std::ostringstream out;
  bbfem::write_medit(mesh, out);
  return out.str();
}

std::string vtu_text(const TetMesh& mesh) {
  std::ostringstream out;
  bbfem::write_vtu_mesh(mesh, out);
  return out.str();
}

// ------------------------------------------------------------ writing

TEST(MeshIo, BoxRoundTripsExactly) {
  const TetMesh mesh = the_box();
  expect_identical(mesh, read_text(medit_text(mesh)));
  expect_identical(mesh, read_vtu_text(vtu_text(mesh)));
}

TEST(MeshIo, CoordinatesNeedingAll17DigitsRoundTripExactly) {
  // 1/3, pi and 0.1 have no short decimal form, and next to 1e5 the last
  // bits of 1e-7 need all 17 significant digits.
  const TetMesh box =
      bbfem::box_mesh(Vec3(0.1, 1.0 / 3, M_PI), {2, 3, 1}, Vec3(-1e-7, 2.0 / 7, 1e5 + 1e-7));
  // -0 and the smallest subnormal, which a printf-style "%g" would lose.
  TetMesh tet;
  tet.vertices = {Vec3(-0.0, 0, 0), Vec3(1, 5e-324, 0), Vec3(0, 1, -0.0), Vec3(0, 0, 1)};
  tet.tets = {{0, 1, 2, 3}};
  for (const TetMesh* mesh : std::initializer_list<const TetMesh*>{&box, &tet}) {
    expect_identical(*mesh, read_text(medit_text(*mesh)));
    expect_identical(*mesh, read_vtu_text(vtu_text(*mesh)));
  }
}

TEST(MeshIo, WriterUsesTheDocumentedLayout) {
  TetMesh mesh;
  mesh.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 0.1)};
  mesh.tets = {{0, 1, 2, 3}};
  EXPECT_EQ(medit_text(mesh),
            "MeshVersionFormatted 2\nDimension 3\nVertices\n4\n"
            " 0 0 0 0\n 1 0 0 0\n 0 1 0 0\n 0 0 0.10000000000000001 0\n"
            "Tetrahedra\n1\n 1 2 3 4 0\nEnd\n");
}

TEST(MeshIo, VtuWriterUsesTheDocumentedLayout) {
  TetMesh mesh = unit_tet();
  mesh.vertices[3].z() = 0.1;
  EXPECT_EQ(vtu_text(mesh),
            "<?xml version=\"1.0\"?>\n"
            "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
            "  <UnstructuredGrid>\n"
            "    <Piece NumberOfPoints=\"4\" NumberOfCells=\"1\">\n"
            "      <Points>\n"
            "        <DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">\n"
            "          0 0 0\n          1 0 0\n          0 1 0\n          0 0 0.10000000000000001\n"
            "        </DataArray>\n"
            "      </Points>\n"
            "      <Cells>\n"
            "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n"
            "          0 1 2 3\n"
            "        </DataArray>\n"
            "        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n"
            "          4\n"
            "        </DataArray>\n"
            "        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n"
            "          10\n"
            "        </DataArray>\n"
            "      </Cells>\n"
            "    </Piece>\n"
            "  </UnstructuredGrid>\n"
            "</VTKFile>\n");
}

TEST(MeshIo, WriteMeshLeavesNoTemporaryAndReadsBack) {
  const TempDir dir;
  for (const char* name : {"box.mesh", "box.vtu"}) {
    SCOPED_TRACE(name);
    const std::string path = (dir.path() / name).string();
    const TetMesh mesh = the_box();
    bbfem::write_mesh(mesh, path);
    EXPECT_EQ(dir.files(), std::vector<std::string>{name});
    expect_identical(mesh, bbfem::read_mesh(path));

    // Replacing an existing file goes through the same rename.
    const TetMesh smaller = bbfem::box_mesh(Vec3(1, 1, 1), {1, 1, 1});
    bbfem::write_mesh(smaller, path);
    EXPECT_EQ(dir.files(), std::vector<std::string>{name});
    expect_identical(smaller, bbfem::read_mesh(path));
    fs::remove(path);
  }
}

TEST(MeshIo, WriteMeshFailureNamesThePathAndLeavesNothing) {
  const TempDir dir;
  for (const char* name : {"box.mesh", "box.vtu"}) {
    const std::string path = (dir.path() / "no_such_folder" / name).string();
    const std::string message =
        error_of([&] { bbfem::write_mesh(bbfem::box_mesh(Vec3(1, 1, 1), {1, 1, 1}), path); });
    EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
    EXPECT_TRUE(dir.files().empty());
  }
}

// ------------------------------------------------------------ file names

TEST(MeshIo, OtherExtensionsAreRejected) {
  EXPECT_EQ(error_of([] { bbfem::read_mesh("model.vtk"); }),
            "model.vtk: unsupported mesh format '.vtk' (expected .mesh, .msh, .node, .ele, .vtu or .veg)");
  EXPECT_EQ(error_of([] { bbfem::read_mesh("model.meshb"); }),
            "model.meshb: unsupported mesh format '.meshb' (expected .mesh, .msh, .node, .ele, .vtu or .veg)");
  EXPECT_EQ(error_of([] { bbfem::write_mesh(TetMesh{}, "model.msh"); }),
            "model.msh: unsupported mesh format '.msh' (expected .mesh or .vtu)");
  EXPECT_EQ(error_of([] { bbfem::write_mesh(TetMesh{}, "model.node"); }),
            "model.node: unsupported mesh format '.node' (expected .mesh or .vtu)");
  EXPECT_NE(error_of([] { bbfem::read_mesh("model"); }).find("model: unsupported mesh format"),
            std::string::npos);
}

TEST(MeshIo, ExtensionIsCaseInsensitive) {
  const TempDir dir;
  const TetMesh cube = bbfem::box_mesh(Vec3(1, 1, 1), {1, 1, 1});
  for (const char* name : {"BOX.MESH", "Box.Vtu"}) {
    const std::string path = (dir.path() / name).string();
    bbfem::write_mesh(cube, path);
    EXPECT_EQ(bbfem::read_mesh(path).num_tets(), 6);
  }
  write_text(dir.path() / "BOX.MSH", msh22_text(cube));
  expect_identical(cube, bbfem::read_mesh((dir.path() / "BOX.MSH").string()));
  const auto [node, ele] = tetgen_texts(cube, 1);
  write_text(dir.path() / "BOX.NODE", node);
  write_text(dir.path() / "BOX.ELE", ele);
  expect_identical(cube, bbfem::read_mesh((dir.path() / "BOX.NODE").string()));
  expect_identical(cube, bbfem::read_mesh((dir.path() / "BOX.ELE").string()));
}

TEST(MeshIo, MissingFileNamesThePath) {
  for (const char* name : {"no_such_file.mesh", "no_such_file.msh", "no_such_file.vtu", "no_such_file.node"}) {
    const std::string path = (kDataDir / name).string();
    EXPECT_EQ(error_of([&] { bbfem::read_mesh(path); }), path + ": cannot open: No such file or directory");
  }
}

TEST(MeshIo, TetgenNeedsBothFiles) {
  const TempDir dir;
  const auto [node, ele] = tetgen_texts(bbfem::box_mesh(Vec3(1, 1, 1), {1, 1, 1}), 1);
  write_text(dir.path() / "only_node.node", node);
  write_text(dir.path() / "only_ele.ele", ele);
  const std::string missing_ele = (dir.path() / "only_node.ele").string();
  EXPECT_EQ(error_of([&] { bbfem::read_mesh((dir.path() / "only_node.node").string()); }),
            missing_ele + ": cannot open: No such file or directory");
  const std::string missing_node = (dir.path() / "only_ele.node").string();
  EXPECT_EQ(error_of([&] { bbfem::read_mesh((dir.path() / "only_ele.ele").string()); }),
            missing_node + ": cannot open: No such file or directory");
}

TEST(MeshIo, TetgenTakesTheBaseName) {
  // TetGen's outputs are named like box.1.node and box.1.ele.
  const TempDir dir;
  const TetMesh box = the_box();
  const auto [node, ele] = tetgen_texts(box, 0);
  write_text(dir.path() / "box.1.node", node);
  write_text(dir.path() / "box.1.ele", ele);
  expect_identical(box, bbfem::read_tetgen((dir.path() / "box.1").string()));
  expect_identical(box, bbfem::read_tetgen((dir.path() / "box.1.ele").string()));
  expect_identical(box, bbfem::read_mesh((dir.path() / "box.1.node").string()));
}

// ------------------------------------------------------------ every format

// The same box in every format gives exactly the same mesh: the same
// vertices in the same order (the file's order, whatever the tags) and the
// same tets.
TEST(EveryFormat, ReadsTheSameBox) {
  const TempDir dir;
  const TetMesh box = the_box();
  bbfem::write_mesh(box, (dir.path() / "box.mesh").string());
  bbfem::write_mesh(box, (dir.path() / "box.vtu").string());
  write_text(dir.path() / "box22.msh", msh22_text(box));
  write_text(dir.path() / "box41.msh", msh41_text(box));
  const auto [node1, ele1] = tetgen_texts(box, 1);
  write_text(dir.path() / "box1.node", node1);
  write_text(dir.path() / "box1.ele", ele1);
  const auto [node0, ele0] = tetgen_texts(box, 0);
  write_text(dir.path() / "box0.node", node0);
  write_text(dir.path() / "box0.ele", ele0);
  for (const char* name : {"box.mesh", "box.vtu", "box22.msh", "box41.msh", "box1.node", "box0.ele"}) {
    SCOPED_TRACE(name);
    std::vector<std::string> warnings;
    expect_identical(box, bbfem::read_mesh((dir.path() / name).string(), &warnings));
    EXPECT_TRUE(warnings.empty()) << warnings.front();
  }
}

// Vertices that no tet uses are kept by every reader (and written by every
// writer), so that a mesh reads the same from any format.
TEST(EveryFormat, KeepUnusedVertices) {
  const TempDir dir;
  TetMesh mesh = unit_tet();
  mesh.vertices.insert(mesh.vertices.begin() + 1, Vec3(7, 7, 7));
  mesh.vertices.push_back(Vec3(-1, 2, 3));
  mesh.tets = {{0, 2, 3, 4}};
  bbfem::write_mesh(mesh, (dir.path() / "m.mesh").string());
  bbfem::write_mesh(mesh, (dir.path() / "m.vtu").string());
  write_text(dir.path() / "m22.msh", msh22_text(mesh));
  write_text(dir.path() / "m41.msh", msh41_text(mesh));
  const auto [node, ele] = tetgen_texts(mesh, 1);
  write_text(dir.path() / "m.node", node);
  write_text(dir.path() / "m.ele", ele);
  for (const char* name : {"m.mesh", "m.vtu", "m22.msh", "m41.msh", "m.node"}) {
    SCOPED_TRACE(name);
    std::vector<std::string> warnings;
    expect_identical(mesh, bbfem::read_mesh((dir.path() / name).string(), &warnings));
    EXPECT_TRUE(warnings.empty());
  }
}

TEST(EveryFormat, TestLocalWritersWriteWhatTheyClaim) {
  // Guards the cross-format test against writers that miss the point.
  const std::string msh41 = msh41_text(the_box());
  EXPECT_NE(msh41.find("\n100000\n99993\n"), std::string::npos);
  EXPECT_NE(msh41.find("\n2 1 1 18\n"), std::string::npos);  // a parametric block
  EXPECT_NE(tetgen_texts(the_box(), 0).first.find("\n0 0 0 0 0.5 0\n"), std::string::npos);
}

// Each reader's mesh goes through both writers unchanged.
TEST(EveryFormat, ReadMeshesRoundTripThroughTheWriters) {
  const TempDir dir;
  for (const char* name : {"gmsh22_cube.msh", "gmsh41_cube.msh", "gmsh22_quadratic.msh",
                           "tetgen_cube.node", "tetgen_quadratic.node", "paraview_cube.vtu",
                           "vtu_quadratic.vtu", "extra_sections.mesh"}) {
    SCOPED_TRACE(name);
    std::vector<std::string> warnings;
    const TetMesh mesh = bbfem::read_mesh((kDataDir / "good" / name).string(), &warnings);
    for (const char* out : {"out.mesh", "out.vtu"}) {
      const std::string path = (dir.path() / out).string();
      bbfem::write_mesh(mesh, path);
      std::vector<std::string> again;
      expect_identical(mesh, bbfem::read_mesh(path, &again));
      EXPECT_TRUE(again.empty());
    }
  }
}

// The project's own .vtu output (write_vtu of a BB space) reads back as the
// mesh: for p = 2 the quadratic tets give their corners and the edge
// midpoints, which come after the vertices, are dropped.
TEST(EveryFormat, ReadsTheVtuWritersOutput) {
  const TempDir dir;
  const TetMesh box = the_box();
  for (const int degree : {1, 2}) {
    SCOPED_TRACE(degree);
    const bbfem::BBSpace space = bbfem::make_bb_space(box, degree);
    bbfem::VtuFields fields;
    fields.det_F.assign(box.num_tets(), 1.0);
    fields.velocity = Eigen::VectorXd::Constant(3 * space.num_control_points(), 0.5);
    const std::string path = (dir.path() / "frame.vtu").string();
    bbfem::write_vtu(path, space, box, fields);
    std::vector<std::string> warnings;
    expect_identical(box, bbfem::read_mesh(path, &warnings));
    EXPECT_EQ(warnings.size(), degree == 1 ? 0u : 1u);
  }
}

// ------------------------------------------------------------ warnings

TEST(Warnings, QuadraticTetsAreReadAsTheirCorners) {
  const TetMesh tet = unit_tet();
  const std::map<std::string, std::vector<std::string>> expected = {
      {"gmsh22_quadratic.msh",
       {"gmsh22_quadratic.msh:20: warning: 1 10-node tetrahedron (element type 11) read as its 4 "
        "corners (6 mid-edge nodes dropped)"}},
      {"tetgen_quadratic.ele",
       {"tetgen_quadratic.ele:1: warning: 1 10-node tetrahedron read as its 4 corners (6 mid-edge "
        "nodes dropped)"}},
      {"vtu_quadratic.vtu",
       {"vtu_quadratic.vtu:2: warning: 1 quadratic tetrahedron (cell type 24) read as its 4 corners "
        "(6 mid-edge nodes dropped)"}},
  };
  for (const auto& [name, messages] : expected) {
    SCOPED_TRACE(name);
    const fs::path path = kDataDir / "good" / name;
    std::vector<std::string> warnings;
    expect_identical(tet, bbfem::read_mesh(path.string(), &warnings));
    ASSERT_EQ(warnings.size(), messages.size());
    for (std::size_t i = 0; i < messages.size(); ++i)
      EXPECT_EQ(warnings[i], (path.parent_path() / messages[i]).string());
  }
}

TEST(Warnings, ReadMeshPrintsThemToStderrWithoutAList) {
  const std::string path = (kDataDir / "good" / "gmsh22_quadratic.msh").string();
  ::testing::internal::CaptureStderr();
  const TetMesh mesh = bbfem::read_mesh(path);
  const std::string printed = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(mesh.num_tets(), 1);
  EXPECT_EQ(printed, path + ":20: warning: 1 10-node tetrahedron (element type 11) read as its 4 "
                            "corners (6 mid-edge nodes dropped)\n");
  // The stream readers keep quiet without a list.
  ::testing::internal::CaptureStderr();
  std::istringstream in(read_file(path));
  EXPECT_EQ(bbfem::read_gmsh(in, path).num_tets(), 1);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

TEST(Warnings, LowerDimensionalVtuCellsAreSkipped) {
  std::vector<std::string> warnings;
  const TetMesh mesh = bbfem::read_mesh((kDataDir / "good" / "paraview_cube.vtu").string(), &warnings);
  expect_identical(bbfem::box_mesh(Vec3(1, 1, 1), {1, 1, 1}), mesh);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("paraview_cube.vtu:48: warning: 2 cells of dimension 0 to 2 "
                             "(vertices, lines, faces) were skipped"),
            std::string::npos)
      << warnings[0];
}

// ------------------------------------------------------------ valid files

enum class Shape { any, unit_cube, unit_tet };

struct GoodFile {
  const char* name;  // a TetGen mesh by its .node file
  int vertices;
  int tets;
  std::size_t warnings;
  Shape shape;
};

const GoodFile kGoodFiles[] = {
    {"cube_commented.mesh", 8, 6, 0, Shape::unit_cube},  // comments, blank lines, tabs, trailing spaces
    {"crlf_lowercase.mesh", 4, 1, 0, Shape::any},        // CRLF, version 1, "dimension\n3", '+', exponents
    {"extra_sections.mesh", 12, 12, 0, Shape::any},      // skipped sections, counts on either line, no End
    {"single_line.mesh", 4, 1, 0, Shape::any},           // the whole file on one line
    // $PhysicalNames with spaces, $Comments holding "$Nodes", points, lines
    // and triangles, 3 tags, "1.0", "1e0", "+1", a trailing $NodeData
    {"gmsh22_cube.msh", 8, 6, 0, Shape::unit_cube},
    // $Entities, sparse tags in 3 entity blocks (one parametric), point,
    // triangle and tet blocks, a trailing $Periodic
    {"gmsh41_cube.msh", 8, 6, 0, Shape::unit_cube},
    // a 10-node tet (and a 6-node triangle) whose mid-edge nodes come first
    {"gmsh22_quadratic.msh", 4, 1, 1, Shape::unit_tet},
    // numbered from 1, an attribute, boundary markers, comments everywhere
    {"tetgen_cube.node", 8, 6, 0, Shape::unit_cube},
    // numbered from 0, a 10-node tet (-o2)
    {"tetgen_quadratic.node", 4, 1, 1, Shape::unit_tet},
    // ParaView's ASCII output: Float32, <InformationKey>, FieldData, point and
    // (binary, unread) cell data, entities, single quotes, two triangles
    {"paraview_cube.vtu", 8, 6, 1, Shape::unit_cube},
    // one line, Int32, the Cells arrays in another order, a quadratic tet
    {"vtu_quadratic.vtu", 4, 1, 1, Shape::unit_tet},
};

TetMesh read_good(const GoodFile& file, std::vector<std::string>* warnings = nullptr) {
  return bbfem::read_mesh((kDataDir / "good" / file.name).string(), warnings);
}

TEST(GoodFiles, ReadWithTheExpectedCounts) {
  for (const GoodFile& file : kGoodFiles) {
    SCOPED_TRACE(file.name);
    std::vector<std::string> warnings;
    const TetMesh mesh = read_good(file, &warnings);
    EXPECT_EQ(mesh.num_vertices(), file.vertices);
    EXPECT_EQ(mesh.num_tets(), file.tets);
    EXPECT_EQ(warnings.size(), file.warnings);
    if (file.shape == Shape::unit_cube) expect_identical(bbfem::box_mesh(Vec3(1, 1, 1), {1, 1, 1}), mesh);
    if (file.shape == Shape::unit_tet) expect_identical(unit_tet(), mesh);
  }
}

TEST(GoodFiles, EveryFileIsListed) {
  std::vector<std::string> listed;
  for (const GoodFile& file : kGoodFiles) listed.push_back(file.name);
  std::sort(listed.begin(), listed.end());
  EXPECT_EQ(files_in(kDataDir / "good", {".mesh", ".msh", ".node", ".vtu"}), listed);
  // Each .ele goes with a listed .node.
  for (const std::string& ele : files_in(kDataDir / "good", {".ele"}))
    EXPECT_TRUE(std::count(listed.begin(), listed.end(), fs::path(ele).stem().string() + ".node"))
        << ele;
}

// The file's text read by the reader of its format, from memory.
TetMesh read_as(const std::string& name, const std::string& text, const std::string& ele_text = "") {
  const std::string ext = fs::path(name).extension().string();
  if (ext == ".msh") return read_gmsh_text(text);
  if (ext == ".vtu") return read_vtu_text(text);
  if (ext == ".node") return read_tetgen_text(text, ele_text);
  return read_text(text);
}

TEST(GoodFiles, ReadTheSameWithCrlfLineEndings) {
  for (const GoodFile& file : kGoodFiles) {
    SCOPED_TRACE(file.name);
    const fs::path path = kDataDir / "good" / file.name;
    const std::string text = read_file(path);
    const std::string ele = read_file(fs::path(path).replace_extension(".ele"));
    expect_identical(read_as(file.name, text, ele), read_as(file.name, to_crlf(text), to_crlf(ele)));
  }
}

TEST(GoodFiles, CrlfFileReallyHasCrlf) {
  // Guards the corpus against an editor or checkout that normalises endings.
  EXPECT_NE(read_file(kDataDir / "good" / "crlf_lowercase.mesh").find("\r\n"), std::string::npos);
  EXPECT_NE(read_file(kDataDir / "malformed" / "crlf_nan_coordinate.mesh").find("\r\n"),
            std::string::npos);
}

// ------------------------------------------------------------ malformed files

struct MalformedFile {
  const char* name;     // a TetGen case by the file at fault, .node or .ele
  const char* message;  // expected part of the error, from the file name on
};

// One entry per file of tests/data/malformed (checked below; a TetGen case
// is a .node and a .ele). The message is matched from the file name on, so
// the line number is checked too.
const MalformedFile kMalformedFiles[] = {
    // ---------------------------------------------------------- medit
    {"empty.mesh", "empty.mesh:1: expected 'MeshVersionFormatted', found end of file"},
    {"comments_only.mesh",
     "comments_only.mesh:1: expected 'MeshVersionFormatted', found end of file"},
    {"binary_garbage.mesh",
     "binary_garbage.mesh:1: unexpected '\\x01\\x02\\x03\\xfe\\xffGARBAGE\\x00\\x10binary...' "
     "at the start of the file"},
    {"missing_version.mesh",
     "missing_version.mesh:2: expected 'MeshVersionFormatted' at the start of the file, found "
     "'Dimension'"},
    {"bad_version.mesh",
     "bad_version.mesh:1: expected a version 1 to 4 after 'MeshVersionFormatted', found '7'"},
    {"dimension_2.mesh", "dimension_2.mesh:2: expected 'Dimension 3', found 'Dimension 2'"},
    {"missing_dimension.mesh", "missing_dimension.mesh:2: 'Vertices' before 'Dimension 3'"},
    {"unknown_keyword.mesh", "unknown_keyword.mesh:13: unknown keyword 'Foo'"},
    {"duplicate_vertices_section.mesh",
     "duplicate_vertices_section.mesh:13: second 'Vertices' section (the first is on line 3)"},
    {"missing_vertices.mesh", "missing_vertices.mesh:3: 'Tetrahedra' before 'Vertices'"},
    {"missing_tetrahedra.mesh",
     "missing_tetrahedra.mesh:13: missing 'Tetrahedra' section (reached 'End')"},
    // counts
    {"vertices_without_count.mesh",
     "vertices_without_count.mesh:4: expected a count after 'Vertices', found 'eight'"},
    {"negative_count.mesh", "negative_count.mesh:4: vertex count -4 is negative"},
    {"huge_count.mesh", "huge_count.mesh:4: vertex count 99999999999 is larger than the file can hold"},
    {"count_overflow.mesh",
     "count_overflow.mesh:4: vertex count 99999999999999999999999 is larger than the file can hold"},
    {"huge_tet_count.mesh",
     "huge_tet_count.mesh:14: tetrahedron count 2147483647 is larger than the file can hold"},
    {"empty_tetrahedra.mesh", "empty_tetrahedra.mesh:14: 'Tetrahedra' section has no entries"},
    {"count_larger_than_data.mesh",
     "count_larger_than_data.mesh:13: expected 3 coordinates and a reference for vertex 9 of 9, "
     "found 'Tetrahedra' (the section ends after 8)"},
    {"count_smaller_than_data.mesh",
     "count_smaller_than_data.mesh:20: unexpected number '1' where a section keyword was expected"},
    {"truncated_vertices.mesh",
     "truncated_vertices.mesh:8: expected 3 coordinates and a reference for vertex 4 of 8, found "
     "end of file"},
    {"truncated_tets.mesh",
     "truncated_tets.mesh:17: expected 4 vertex indices and a reference for tetrahedron 3 of 6, "
     "found end of file"},
    {"truncated_triangles.mesh",
     "truncated_triangles.mesh:17: expected 4 integers for 'Triangles' entry 3 of 3, found "
     "'Tetrahedra' (the section ends after 2)"},
    // numbers
    {"nan_coordinate.mesh", "nan_coordinate.mesh:6: coordinate 'nan' of vertex 2 is not a finite number"},
    {"inf_coordinate.mesh", "inf_coordinate.mesh:12: coordinate '-inf' of vertex 8 is not a finite number"},
    {"crlf_nan_coordinate.mesh",
     "crlf_nan_coordinate.mesh:12: coordinate 'nan' of vertex 8 is not a finite number"},
    {"huge_coordinate.mesh",
     "huge_coordinate.mesh:11: coordinate '1e999' of vertex 7 is out of the range of a double"},
    {"non_numeric.mesh",
     "non_numeric.mesh:9: expected a number for coordinate 3 of vertex 5, found 'one'"},
    {"number_with_suffix.mesh",
     "number_with_suffix.mesh:10: expected a number for coordinate 1 of vertex 6, found '1.0abc'"},
    {"binary_in_vertices.mesh",
     "binary_in_vertices.mesh:7: expected a number for coordinate 1 of vertex 3, found "
     "'\\x00\\xff\\x7f'"},
    {"bad_reference.mesh", "bad_reference.mesh:12: expected an integer reference for vertex 8, found 'wall'"},
    {"float_index.mesh",
     "float_index.mesh:15: expected an integer for vertex index 3 of tetrahedron 1, found '4.0'"},
    // vertex indices
    {"zero_index.mesh", "zero_index.mesh:18: vertex index 0 out of range [1, 8] in tetrahedron 1"},
    {"negative_index.mesh", "negative_index.mesh:16: vertex index -6 out of range [1, 8] in tetrahedron 2"},
    {"index_past_end.mesh", "index_past_end.mesh:20: vertex index 9 out of range [1, 8] in tetrahedron 6"},
    {"index_overflow.mesh",
     "index_overflow.mesh:15: vertex index 4294967297 out of range [1, 8] in tetrahedron 1"},
    // found by validate_mesh, reported at the tetrahedron's line
    {"repeated_vertex.mesh", "repeated_vertex.mesh:16: tetrahedron 2 repeats vertex 2"},
    {"zero_volume_tet.mesh", "zero_volume_tet.mesh:17: tetrahedron 3 has zero volume (signed volume 0)"},
    {"inverted_tet.mesh", "inverted_tet.mesh:18: tetrahedron 4 is inverted (signed volume -0.1667)"},
    {"nearly_flat_tet.mesh",
     "nearly_flat_tet.mesh:15: tetrahedron 1 is nearly flat (signed volume 1.667e-14)"},
    {"duplicate_tet.mesh",
     "duplicate_tet.mesh:19: tetrahedron 5 has the same vertices as tetrahedron 2 (line 16)"},
    // ---------------------------------------------------------- gmsh
    {"msh22_count_larger_than_data.msh", "msh22_count_larger_than_data.msh:14: expected the tag of node 9 of 9, found '$EndNodes'"},
    {"msh22_count_smaller_than_data.msh", "msh22_count_smaller_than_data.msh:22: expected '$EndElements' after 5 elements, found '6' (is the count too small?)"},
    {"msh22_duplicate_tet.msh", "msh22_duplicate_tet.msh:23: element 7 has the same vertices as element 2 (line 18)"},
    {"msh22_elements_before_nodes.msh", "msh22_elements_before_nodes.msh:4: '$Elements' before '$Nodes' (the nodes must come first)"},
    {"msh22_hexahedron.msh", "msh22_hexahedron.msh:17: element type 5 (8-node hexahedron) is not supported: only tetrahedra (types 4 and 11) are read"},
    {"msh22_nan_coordinate.msh", "msh22_nan_coordinate.msh:6: coordinate z of node 1 is not a finite number ('nan')"},
    {"msh22_negative_node_tag.msh", "msh22_negative_node_tag.msh:7: node tag -2 is not a positive integer"},
    {"msh22_truncated_elements.msh", "msh22_truncated_elements.msh:21: expected 4 node tags for element 8 (4-node tetrahedron), found end of file"},
    {"msh22_unknown_keyword.msh", "msh22_unknown_keyword.msh:4: unexpected 'Nodes' where a section such as '$Nodes' was expected"},
    {"msh22_unknown_node.msh", "msh22_unknown_node.msh:18: element 2 references node 99, which '$Nodes' does not define"},
    {"msh22_unterminated_section.msh", "msh22_unterminated_section.msh:26: section '$Comments' (line 4) is not closed: expected '$EndComments', found end of file"},
    {"msh41_block_larger_than_header.msh", "msh41_block_larger_than_header.msh:6: node entity block 1 of 1 holds 9 nodes, more than the 8 left of the 8 announced on line 5"},
    {"msh41_duplicate_node_tag.msh", "msh41_duplicate_node_tag.msh:9: node tag 2 appears twice (first on line 8)"},
    {"msh41_huge_count.msh", "msh41_huge_count.msh:5: node count 99999999999 is larger than the file can hold (196 bytes left)"},
    {"msh41_inf_coordinate.msh", "msh41_inf_coordinate.msh:22: coordinate z of node 8 is not a finite number ('-inf')"},
    {"msh41_missing_end_nodes.msh", "msh41_missing_end_nodes.msh:23: expected '$EndNodes' after the 8 nodes, found '$Elements'"},
    {"msh41_zero_volume_tet.msh", "msh41_zero_volume_tet.msh:27: element 1 has zero volume (signed volume 0)"},
    {"msh_binary.msh", "msh_binary.msh:2: binary .msh files are not supported (file-type 1 in $MeshFormat): save the mesh as ASCII (gmsh option Mesh.Binary = 0)"},
    {"msh_garbage.msh", "msh_garbage.msh:1: expected '$MeshFormat' at the start of the file, found '\\x7fELF\\x02\\x01\\x01\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x03\\x00>\\x00' (is this a Gmsh .msh file?)"},
    {"msh_version_3.msh", "msh_version_3.msh:2: unsupported .msh version '3.0' (only versions 2.2 and 4.1 are read)"},
    // ---------------------------------------------------------- TetGen
    {"tetgen_dimension_2.node", "tetgen_dimension_2.node:1: dimension 2 in the .node header: only 3-D meshes are read"},
    {"tetgen_duplicate_tet.ele", "tetgen_duplicate_tet.ele:7: tetrahedron 6 has the same vertices as tetrahedron 1 (line 2)"},
    {"tetgen_extra_field.node", "tetgen_extra_field.node:3: unexpected '7' after the 4 fields of point 2 (number, x, y, z)"},
    {"tetgen_first_number.node", "tetgen_first_number.node:2: the first point is numbered 5 (TetGen numbers points from 0 or 1)"},
    {"tetgen_huge_count.node", "tetgen_huge_count.node:1: point count 99999999999 is larger than the file can hold (71 bytes left)"},
    {"tetgen_index_zero.ele", "tetgen_index_zero.ele:2: point index 0 out of range [1, 8] in tetrahedron 1"},
    {"tetgen_inverted_tet.ele", "tetgen_inverted_tet.ele:4: tetrahedron 3 is inverted (signed volume -0.1667)"},
    {"tetgen_missing_field.node", "tetgen_missing_field.node:4: point 3 has 3 fields, expected 4 (number, x, y, z)"},
    {"tetgen_nan_coordinate.node", "tetgen_nan_coordinate.node:3: coordinate x of point 2 is not a finite number ('nan')"},
    {"tetgen_not_consecutive.node", "tetgen_not_consecutive.node:6: point number 6 where 5 was expected (points are numbered consecutively from 1)"},
    {"tetgen_six_corners.ele", "tetgen_six_corners.ele:1: nodes per tetrahedron 6 in the .ele header: expected 4 or 10"},
    {"tetgen_truncated_ele.ele", "tetgen_truncated_ele.ele:5: expected tetrahedron 5 of 6, found end of file"},
    {"tetgen_zero_based_index_past_end.ele", "tetgen_zero_based_index_past_end.ele:7: point index 8 out of range [0, 7] in tetrahedron 5"},
    // ---------------------------------------------------------- VTK
    {"vtu_appended.vtu", "vtu_appended.vtu:18: the 'connectivity' DataArray has format=\"appended\": only ASCII data is supported (write the file with ASCII data, e.g. ParaView's Data Mode: Ascii)"},
    {"vtu_bad_entity.vtu", "vtu_bad_entity.vtu:4: unknown entity '&' in the value of attribute 'Name' (write '&' as '&amp;')"},
    {"vtu_binary.vtu", "vtu_binary.vtu:6: the 'Points' DataArray has format=\"binary\" (base64): only ASCII data is supported (write the file with ASCII data, e.g. ParaView's Data Mode: Ascii)"},
    {"vtu_count_larger_than_data.vtu", "vtu_count_larger_than_data.vtu:15: the 'Points' DataArray holds 24 numbers, expected 3 x 9 = 27 for NumberOfPoints=\"9\" (line 4)"},
    {"vtu_duplicate_tet.vtu", "vtu_duplicate_tet.vtu:24: cell 5 has the same vertices as cell 0 (line 19)"},
    {"vtu_garbage.vtu", "vtu_garbage.vtu:1: unexpected text '\\x89PNG' before <VTKFile>"},
    {"vtu_hexahedron.vtu", "vtu_hexahedron.vtu:31: cell 6 has type 12 (hexahedron): only tetrahedra (types 10 and 24) are read, mixed meshes are not supported"},
    {"vtu_index_out_of_range.vtu", "vtu_index_out_of_range.vtu:21: cell 2 references point 8, out of range [0, 8)"},
    {"vtu_mismatched_tag.vtu", "vtu_mismatched_tag.vtu:17: expected </Piece> (opened on line 4), found </Point>"},
    {"vtu_missing_offsets.vtu", "vtu_missing_offsets.vtu:17: <Cells> has no 'offsets' DataArray"},
    {"vtu_nan_coordinate.vtu", "vtu_nan_coordinate.vtu:9: coordinate z of point 2 is not a finite number ('nan')"},
    {"vtu_offsets_decreasing.vtu", "vtu_offsets_decreasing.vtu:27: offset 12 of cell 4 is less than the one before (16)"},
    {"vtu_polydata.vtu", "vtu_polydata.vtu:2: VTKFile type 'PolyData' is not supported (expected \"UnstructuredGrid\", a .vtu file)"},
    {"vtu_truncated.vtu", "vtu_truncated.vtu:11: unexpected end of file inside <DataArray> (opened on line 6)"},
    {"vtu_two_components.vtu", "vtu_two_components.vtu:6: the 'Points' DataArray has NumberOfComponents=\"2\", expected 3"},
    {"vtu_unclosed_comment.vtu", "vtu_unclosed_comment.vtu:2: comment '<!--' is not closed: expected '-->' before the end of the file"},
    {"vtu_zero_volume_tet.vtu", "vtu_zero_volume_tet.vtu:19: cell 0 has zero volume (signed volume 0)"},
};

class Malformed : public ::testing::TestWithParam<MalformedFile> {};

TEST_P(Malformed, FailsWithALocatedOneLineMessage) {
  const std::string path = (kDataDir / "malformed" / GetParam().name).string();
  ASSERT_TRUE(fs::exists(path)) << path;
  std::vector<std::string> warnings;
  const std::string message = error_of([&] { bbfem::read_mesh(path, &warnings); });
  EXPECT_EQ(message.rfind(path + ":", 0), 0u) << message;
  EXPECT_NE(message.find(GetParam().message), std::string::npos)
      << "  message: " << message << "\n expected: " << GetParam().message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

std::string test_name(const ::testing::TestParamInfo<MalformedFile>& info) {
  std::string name = fs::path(info.param.name).stem().string();
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(Corpus, Malformed, ::testing::ValuesIn(kMalformedFiles), test_name);

TEST(MalformedFiles, EveryFileHasAnExpectation) {
  std::set<std::string> expected, cases;
  std::map<std::string, int> per_format;
  for (const MalformedFile& file : kMalformedFiles) {
    EXPECT_TRUE(expected.insert(file.name).second) << "listed twice: " << file.name;
    const fs::path path(file.name);
    const std::string ext = path.extension().string();
    const bool tetgen = ext == ".node" || ext == ".ele";
    ++per_format[tetgen ? ".node/.ele" : ext];
    if (tetgen) {
      EXPECT_TRUE(cases.insert(path.stem().string()).second) << "TetGen case listed twice: " << file.name;
      for (const char* part : {".node", ".ele"})
        EXPECT_TRUE(fs::exists(kDataDir / "malformed" / (path.stem().string() + part)))
            << "TetGen case without its " << part << ": " << file.name;
    }
  }
  for (const std::string& name :
       files_in(kDataDir / "malformed", {".mesh", ".msh", ".node", ".ele", ".vtu"})) {
    const fs::path path(name);
    const bool tetgen = path.extension() == ".node" || path.extension() == ".ele";
    EXPECT_TRUE(expected.count(name) || (tetgen && cases.count(path.stem().string())))
        << "no expected message for malformed/" << name;
  }
  // Nothing else lives there.
  for (const auto& entry : fs::directory_iterator(kDataDir / "malformed"))
    EXPECT_TRUE(std::set<std::string>({".mesh", ".msh", ".node", ".ele", ".vtu"})
                    .count(entry.path().extension().string()))
        << entry.path();
  EXPECT_GE(expected.size(), 60u);
  for (const char* format : {".mesh", ".msh", ".node/.ele", ".vtu"})
    EXPECT_GE(per_format[format], 6) << format;
}

// ------------------------------------------------------------ medit details

TEST(ReadMedit, MessagesNameTheSource) {
  const std::string message = error_of([] { read_text("", "from memory"); });
  EXPECT_EQ(message, "from memory:1: expected 'MeshVersionFormatted', found end of file");
}

TEST(ReadMedit, CrlfLinesAreCountedOnce) {
  const std::string text = "MeshVersionFormatted 2\r\nDimension 3\r\n\r\n# comment\r\nVertices\r\n1\r\n0 0 x 0\r\n";
  EXPECT_EQ(error_of([&] { read_text(text); }),
            "test.mesh:7: expected a number for coordinate 3 of vertex 1, found 'x'");
}

TEST(ReadMedit, LongTokensAreCutTo20Characters) {
  const std::string message =
      error_of([] { read_text("MeshVersionFormatted 2 Dimension 3 " + std::string(500, 'A')); });
  EXPECT_EQ(message, "test.mesh:1: unknown keyword '" + std::string(20, 'A') + "...'");
}

TEST(ReadMedit, CommentEndsAToken) {
  const TetMesh mesh = read_text(
      "MeshVersionFormatted 2#c\nDimension 3\nVertices 4\n0 0 0 0\n1 0 0 0\n0 1 0 0\n"
      "0 0 1 0#no space before the comment\nTetrahedra 1 1 2 3 4 0\n");
  EXPECT_EQ(mesh.num_tets(), 1);
}

TEST(ReadMedit, CountIsBoundByTheBytesLeftNotByTheValue) {
  // 2^31 - 1 vertices would be 48 GB; the count must fail before any reserve.
  const std::string message = error_of(
      [] { read_text("MeshVersionFormatted 2\nDimension 3\nVertices 2147483647\n0 0 0 0\n"); });
  EXPECT_NE(message.find("test.mesh:3: vertex count 2147483647 is larger than the file can hold"),
            std::string::npos)
      << message;
}

TEST(ReadMedit, WhatFollowsEndIsNotRead) {
  const std::string cube = read_file(kDataDir / "good" / "cube_commented.mesh");
  EXPECT_EQ(read_text(cube + "\x01\x02 not part of the mesh\n").num_tets(), 6);
}

TEST(ReadMedit, UnusedVerticesAreKept) {
  TetMesh mesh = unit_tet();
  mesh.vertices.push_back(Vec3(5, 5, 5));
  expect_identical(mesh, read_text(medit_text(mesh)));
}

// ------------------------------------------------------------ gmsh details

const std::string kTet22Nodes =
    "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n$EndNodes\n";

TEST(ReadGmsh, SparseTagsInAnyOrderKeepTheFileOrder) {
  const TetMesh mesh = read_gmsh_text(
      "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n40 0 0 1\n7 1 0 0\n1000000000000 0 1 0\n"
      "3 0 0 0\n$EndNodes\n$Elements\n1\n9 4 0 3 7 1000000000000 40\n$EndElements\n");
  TetMesh expected;
  expected.vertices = {Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 0)};
  expected.tets = {{3, 1, 2, 0}};
  expect_identical(expected, mesh);
}

TEST(ReadGmsh, ValidationNamesElementAndNodeTags) {
  EXPECT_EQ(error_of([] {
              read_gmsh_text(kTet22Nodes + "$Elements\n2\n10 4 2 1 1 1 2 3 4\n20 4 0 1 2 2 4\n$EndElements\n");
            }),
            "test.msh:14: element 20 repeats node 2");
  EXPECT_EQ(error_of([] {
              read_gmsh_text(kTet22Nodes + "$Elements\n1\n10 4 2 1 1 1 3 2 4\n$EndElements\n");
            }),
            "test.msh:13: element 10 is inverted (signed volume -0.1667)");
}

TEST(ReadGmsh, UnknownSectionsAreSkippedButMustBeClosed) {
  const std::string elements = "$Elements\n1\n1 4 0 1 2 3 4\n$EndElements\n";
  EXPECT_EQ(read_gmsh_text(kTet22Nodes + "$Foo\n$Nodes 1 2 3 \x01\xff\n$EndFoo\n" + elements).num_tets(), 1);
  EXPECT_EQ(error_of([&] { read_gmsh_text(kTet22Nodes + elements + "$Foo\nbar\n"); }),
            "test.msh:16: section '$Foo' (line 15) is not closed: expected '$EndFoo', found end of file");
  EXPECT_EQ(error_of([&] { read_gmsh_text(kTet22Nodes + "$EndFoo\n" + elements); }),
            "test.msh:11: '$EndFoo' without a section to end");
}

TEST(ReadGmsh, PhysicalNamesAreQuotedOnTheirLine) {
  const std::string tail = kTet22Nodes.substr(std::strlen("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n")) +
                           "$Elements\n1\n1 4 0 1 2 3 4\n$EndElements\n";
  const std::string head = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n";
  EXPECT_EQ(read_gmsh_text(head + "3 1 \"a name with $ and spaces\"\n$EndPhysicalNames\n" + tail).num_tets(), 1);
  EXPECT_EQ(error_of([&] { read_gmsh_text(head + "3 1 \"open\n$EndPhysicalNames\n" + tail); }),
            "test.msh:6: the name of physical group 1 has no closing '\"' on its line");
  EXPECT_EQ(error_of([&] { read_gmsh_text(head + "3 1\n\"next line\"\n$EndPhysicalNames\n" + tail); }),
            "test.msh:6: expected a quoted name after physical tag 1, found '\"next'");
}

TEST(ReadGmsh, OtherThreeDimensionalElementsAreRejected) {
  EXPECT_EQ(error_of([] {
              read_gmsh_text(kTet22Nodes + "$Elements\n1\n1 29 0 1 2 3 4 1 2 3 4 1 2 3 4 1 2 3 4 1 2 3 4\n$EndElements\n");
            }),
            "test.msh:13: element type 29 (20-node tetrahedron) is not supported: only tetrahedra "
            "(types 4 and 11) are read");
  EXPECT_EQ(error_of([] { read_gmsh_text(kTet22Nodes + "$Elements\n1\n1 200 0 1\n$EndElements\n"); }),
            "test.msh:13: unknown element type 200");
}

TEST(ReadGmsh, FileWithoutTetsIsRejected) {
  EXPECT_EQ(error_of([] { read_gmsh_text(kTet22Nodes + "$Elements\n1\n1 2 0 1 2 3\n$EndElements\n"); }),
            "test.msh:11: no tetrahedra (element type 4 or 11) among the 1 elements of '$Elements'");
}

TEST(ReadGmsh, Version41HeadersAreChecked) {
  const std::string head = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n";
  EXPECT_EQ(error_of([&] { read_gmsh_text(head + "1 4 1 2\n"); }),
            "test.msh:5: the 4 nodes cannot have distinct tags in [1, 2]");
  EXPECT_EQ(error_of([&] { read_gmsh_text(head + "1 1 1 1\n3 1 0 1\n2\n0 0 0\n$EndNodes\n"); }),
            "test.msh:7: node tag 2 is outside the range [1, 1] announced on line 5");
  EXPECT_EQ(error_of([&] { read_gmsh_text(head + "2 1 1 1\n3 1 0 1\n1\n0 0 0\n$EndNodes\n"); }),
            "test.msh:9: expected an integer for the entity dimension of node entity block 2 of 2, "
            "found '$EndNodes'");
  EXPECT_EQ(error_of([&] {
              read_gmsh_text(head + "1 4 1 4\n3 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n$EndNodes\n"
                                    "$Elements\n1 1 1 1\n2 1 4 1\n1 1 2 3 4\n$EndElements\n");
            }),
            "test.msh:18: element type 4 (4-node tetrahedron) in element entity block 1 of 1 of dimension 2");
}

TEST(ReadGmsh, OldAndBinaryFormatsSayWhatTheyAre) {
  EXPECT_EQ(error_of([] { read_gmsh_text("$NOD\n4\n"); }),
            "test.msh:1: found '$NOD': this is a version 1 .msh file (only versions 2.2 and 4.1 are read)");
  EXPECT_EQ(error_of([] { read_gmsh_text("$MeshFormat\n4.0 0 8\n$EndMeshFormat\n"); }),
            "test.msh:2: unsupported .msh version '4.0' (only versions 2.2 and 4.1 are read)");
  EXPECT_NE(error_of([] { read_gmsh_text("$MeshFormat\n2.2 1 8\n"); }).find("test.msh:2: binary .msh files"),
            std::string::npos);
}

// ------------------------------------------------------------ TetGen details

TEST(ReadTetgen, HeadersMayOmitTrailingFields) {
  const TetMesh mesh = read_tetgen_text("4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n", "1\n1 1 2 3 4\n");
  expect_identical(unit_tet(), mesh);
}

TEST(ReadTetgen, EntriesAreLines) {
  EXPECT_EQ(error_of([] { read_tetgen_text("4 3 0 0\n1 0 0\n0\n2 1 0 0\n", "1\n1 1 2 3 4\n"); }),
            "test.node:2: point 1 has 3 fields, expected 4 (number, x, y, z)");
  EXPECT_EQ(error_of([] {
              read_tetgen_text("4 3 1 1\n1 0 0 0 0.5 1\n2 1 0 0 0.5\n", "1\n1 1 2 3 4\n");
            }),
            "test.node:3: point 2 has 5 fields, expected 6 (number, x, y, z, 1 attribute, boundary marker)");
  EXPECT_EQ(error_of([] { read_tetgen_text("4 3 0 0 7\n", ""); }),
            "test.node:1: unexpected '7' after the .node header (points, dimension, attributes, boundary markers)");
  EXPECT_EQ(error_of([] {
              read_tetgen_text("4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n5 1 1 1\n", "1\n1 1 2 3 4\n");
            }),
            "test.node:6: unexpected '5' after the 4 points the header announces");
}

TEST(ReadTetgen, MidEdgePointsThatAreCornersAreKept) {
  // Point 5 is a mid-edge node of the 10-node tet and a corner of the other.
  std::vector<std::string> warnings;
  const TetMesh mesh = read_tetgen_text(
      "11\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n5 0.5 0 0\n6 .5 .5 0\n7 0 .5 0\n8 0 0 .5\n"
      "9 .5 0 .5\n10 0 .5 .5\n11 0.5 0 -1\n",
      "2 10\n1 1 2 3 4 5 6 7 8 9 10\n2 1 3 5 11 1 1 1 1 1 1\n", &warnings);
  ASSERT_EQ(mesh.num_vertices(), 6);
  EXPECT_EQ(mesh.vertices[4], Vec3(0.5, 0, 0));
  EXPECT_EQ(mesh.tets, (std::vector<Tet>{{0, 1, 2, 3}, {0, 2, 4, 5}}));
  EXPECT_EQ(warnings, std::vector<std::string>{"test.ele:1: warning: 2 10-node tetrahedra read as their "
                                               "4 corners (5 mid-edge nodes dropped)"});
}

// ------------------------------------------------------------ VTK details

std::string tet_vtu(const std::string& points_array, const std::string& cells) {
  return "<VTKFile type='UnstructuredGrid'><UnstructuredGrid><Piece NumberOfPoints='4' NumberOfCells='1'>"
         "<Points>" + points_array + "</Points><Cells>" + cells +
         "</Cells></Piece></UnstructuredGrid></VTKFile>";
}

const std::string kTetPoints =
    "<DataArray type='Float64' NumberOfComponents='3' format='ascii'>0 0 0 1 0 0 0 1 0 0 0 1</DataArray>";
const std::string kTetCells =
    "<DataArray type='Int32' Name='connectivity' format='ascii'>0 1 2 3</DataArray>"
    "<DataArray type='Int32' Name='offsets' format='ascii'>4</DataArray>"
    "<DataArray type='UInt8' Name='types' format='ascii'>10</DataArray>";

TEST(ReadVtu, MinimalFileAndItsVariants) {
  expect_identical(unit_tet(), read_vtu_text(tet_vtu(kTetPoints, kTetCells)));
  // A byte order mark, an XML declaration, comments and processing
  // instructions, entities, and <AppendedData> holding raw bytes.
  expect_identical(unit_tet(), read_vtu_text("\xEF\xBB\xBF<?xml version=\"1.0\"?>\n<!-- c -->\n" +
                                             tet_vtu(kTetPoints, "<?pi x?>" + kTetCells) + "\n<!-- after -->\n"));
  const std::string appended =
      "<VTKFile type='UnstructuredGrid'><UnstructuredGrid><Piece NumberOfPoints='4' NumberOfCells='1'>"
      "<Points>" + kTetPoints + "</Points><Cells>" + kTetCells + "</Cells><PointData>"
      "<DataArray type='Float32' Name='T&#x26;&lt;' format='appended' offset='0'/></PointData></Piece>"
      "</UnstructuredGrid><AppendedData encoding='raw'>_\x01<\xff</VTKFile";
  expect_identical(unit_tet(), read_vtu_text(appended));
}

TEST(ReadVtu, Float32PointsAreFloats) {
  const TetMesh mesh = read_vtu_text(tet_vtu(
      "<DataArray type='Float32' NumberOfComponents='3' format='ascii'>0 0 0 0.1 0 0 0 1 0 0 0 1</DataArray>",
      kTetCells));
  EXPECT_EQ(mesh.vertices[1].x(), static_cast<double>(0.1f));
}

TEST(ReadVtu, XmlMistakesAreLocated) {
  EXPECT_EQ(error_of([] { read_vtu_text("<VTKFile type='UnstructuredGrid'\n<UnstructuredGrid>"); }),
            "test.vtu:2: expected an attribute name, '>' or '/>' in <VTKFile>, found '<'");
  EXPECT_EQ(error_of([] { read_vtu_text("<VTKFile type='UnstructuredGrid' type='x'>"); }),
            "test.vtu:1: attribute 'type' appears twice in <VTKFile>");
  EXPECT_EQ(error_of([] { read_vtu_text("<VTKFile type='UnstructuredGrid>\n</VTKFile>\n"); }),
            "test.vtu:2: '<' in the value of attribute 'type' in <VTKFile> (is its closing quote missing?)");
  EXPECT_EQ(error_of([] { read_vtu_text("<VTKFile type='UnstructuredGrid'>\n<![CDATA[x]]>"); }),
            "test.vtu:2: CDATA sections are not supported (a .vtu file has none)");
  EXPECT_EQ(error_of([] { read_vtu_text("<!DOCTYPE x>"); }),
            "test.vtu:1: DOCTYPE declarations are not supported (a .vtu file has none)");
  EXPECT_EQ(error_of([] { read_vtu_text(tet_vtu(kTetPoints, kTetCells) + "<VTKFile/>"); }),
            "test.vtu:1: a second root element <VTKFile> after </VTKFile>");
  EXPECT_EQ(error_of([] { read_vtu_text(""); }),
            "test.vtu:1: expected the root element <VTKFile>, found end of file");
}

TEST(ReadVtu, DataArraysAreChecked) {
  EXPECT_EQ(error_of([] {
              read_vtu_text(tet_vtu(kTetPoints,
                                    "<DataArray type='Float32' Name='connectivity' format='ascii'>0 1 2 3</DataArray>"));
            }),
            "test.vtu:1: the 'connectivity' DataArray has type 'Float32' (expected an integer type such as Int64)");
  EXPECT_EQ(error_of([] {
              read_vtu_text(tet_vtu(kTetPoints, "<DataArray type='UInt8' Name='types' format='ascii'>300</DataArray>"));
            }),
            "test.vtu:1: value 300 in the 'types' DataArray does not fit its type UInt8");
  EXPECT_EQ(error_of([] {
              read_vtu_text(tet_vtu(kTetPoints + kTetPoints, kTetCells));
            }),
            "test.vtu:1: a second <DataArray> in <Points> (the first is on line 1)");
  EXPECT_EQ(error_of([] {
              read_vtu_text(tet_vtu(kTetPoints, "<DataArray type='Int32' Name='connectivity' format='ascii'>"
                                                "0 1 2 3</DataArray><DataArray type='Int32' Name='offsets' "
                                                "format='ascii'>3</DataArray><DataArray type='UInt8' "
                                                "Name='types' format='ascii'>10</DataArray>"));
            }),
            "test.vtu:1: cell 0 (tetra) has 3 points, expected 4");
}

// ------------------------------------------------------------ robustness

// Whatever is wrong, the reader throws std::runtime_error with one
// "<source>:<line>: " line, and nothing else escapes. Returns whether it
// read a mesh (into *mesh).
bool expect_clean_failure_or_mesh(const std::function<TetMesh()>& read, const std::set<std::string>& sources,
                                  const std::string& input, TetMesh* mesh = nullptr) {
  try {
    TetMesh m = read();
    if (mesh) *mesh = std::move(m);
    return true;
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    bool located = false;
    for (const std::string& source : sources) {
      if (message.rfind(source + ":", 0) != 0) continue;
      const std::size_t start = source.size() + 1, colon = message.find(':', start);
      if (colon == std::string::npos || colon == start) continue;
      const std::string line = message.substr(start, colon - start);
      located = std::all_of(line.begin(), line.end(), ::isdigit);
    }
    EXPECT_TRUE(located) << message;
  } catch (...) {
    ADD_FAILURE() << "not a std::runtime_error for input:\n" << input;
  }
  return false;
}

bool same_mesh(const TetMesh& a, const TetMesh& b) {
  if (a.num_vertices() != b.num_vertices() || a.tets != b.tets) return false;
  for (int i = 0; i < a.num_vertices(); ++i)
    if (std::memcmp(a.vertices[i].data(), b.vertices[i].data(), 3 * sizeof(double)) != 0) return false;
  return true;
}

// Every prefix of `text`, and `text` with any one byte changed to one of a
// few telling ones, read by `read`. A strict prefix must fail unless it
// drops only text that carries none of the mesh: a prefix that parses must
// give the full file's mesh, vertex for vertex and tet for tet. Measured on
// the files below, the prefixes that parse drop only a final line break, a
// trailing comment, sections the reader skips ($NodeData, $Periodic), or
// the last digits of an unused (mid-edge) node of a 10-node TetGen mesh:
// 1 to 22 of each file's prefixes, none to another mesh.
void every_truncation_and_byte_change(const std::string& text, const std::function<TetMesh(const std::string&)>& read,
                                      const std::set<std::string>& sources) {
  const TetMesh full = read(text);
  std::size_t shortest = text.size();
  int parsed = 0, different = 0;
  for (std::size_t n = 0; n < text.size(); ++n) {
    const std::string cut = text.substr(0, n);
    TetMesh mesh;
    if (!expect_clean_failure_or_mesh([&] { return read(cut); }, sources, cut, &mesh)) continue;
    ++parsed;
    shortest = std::min(shortest, n);
    if (!same_mesh(mesh, full)) {
      ++different;
      ADD_FAILURE() << "a prefix of " << n << " of " << text.size()
                    << " bytes reads as another mesh; it drops:\n" << text.substr(n);
    }
  }
  std::printf("  %d of %zu strict prefixes parse (%d to another mesh); shortest %zu bytes, dropped: \"%s\"\n",
              parsed, text.size(), different, shortest, text.substr(shortest).c_str());
  for (std::size_t i = 0; i < text.size(); ++i) {
    for (const char c : {'x', '\0', '-', '9', '\n', '#', '\xff', '$', '<', '"'}) {
      std::string changed = text;
      changed[i] = c;
      expect_clean_failure_or_mesh([&] { return read(changed); }, sources, changed);
    }
  }
}

TEST(Robustness, MeditEveryTruncationAndByteChangeFailsCleanly) {
  every_truncation_and_byte_change(read_file(kDataDir / "good" / "extra_sections.mesh"),
                                   [](const std::string& t) { return read_text(t); }, {"test.mesh"});
}

TEST(Robustness, GmshEveryTruncationAndByteChangeFailsCleanly) {
  for (const char* name : {"gmsh22_cube.msh", "gmsh41_cube.msh", "gmsh22_quadratic.msh"}) {
    SCOPED_TRACE(name);
    every_truncation_and_byte_change(read_file(kDataDir / "good" / name),
                                     [](const std::string& t) { return read_gmsh_text(t); }, {"test.msh"});
  }
}

TEST(Robustness, TetgenEveryTruncationAndByteChangeFailsCleanly) {
  for (const char* name : {"tetgen_cube", "tetgen_quadratic"}) {
    SCOPED_TRACE(name);
    const std::string node = read_file(kDataDir / "good" / (std::string(name) + ".node"));
    const std::string ele = read_file(kDataDir / "good" / (std::string(name) + ".ele"));
    every_truncation_and_byte_change(node, [&](const std::string& t) { return read_tetgen_text(t, ele); },
                                     {"test.node", "test.ele"});
    every_truncation_and_byte_change(ele, [&](const std::string& t) { return read_tetgen_text(node, t); },
                                     {"test.node", "test.ele"});
  }
}

TEST(Robustness, VtuEveryTruncationAndByteChangeFailsCleanly) {
  for (const char* name : {"paraview_cube.vtu", "vtu_quadratic.vtu"}) {
    SCOPED_TRACE(name);
    every_truncation_and_byte_change(read_file(kDataDir / "good" / name),
                                     [](const std::string& t) { return read_vtu_text(t); }, {"test.vtu"});
  }
}

}  // namespace
