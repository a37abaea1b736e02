// VTU/PVD output and atomic file writing.
#include "test_support.hpp"
#include <bbfem/util/error.hpp>
#include <bbfem/io/atomic_file.hpp>
#include <bbfem/bb/bb_space.hpp>
#include <bbfem/mesh/tet_mesh.hpp>
#include <bbfem/io/vtu_writer.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace bbfem;

namespace {

/// A fresh empty folder per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    path_ = bbfem_test::scratch_dir("vtu");
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  fs::path operator/(const std::string& name) const { return path_ / name; }
  const fs::path& path() const { return path_; }
  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(path_)) out.push_back(e.path().filename().string());
    return out;
  }

 private:
  fs::path path_;
};

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A tiny reader of the ASCII DataArrays written by write_vtu: the body of
/// the DataArray with Name="name" inside the <section> element.
std::string data_array_text(const std::string& xml, const std::string& section,
                            const std::string& name) {
  const std::size_t s0 = xml.find("<" + section);
  const std::size_t s1 = xml.find("</" + section + ">", s0);
  if (s0 == std::string::npos || s1 == std::string::npos)
    throw std::runtime_error("no section " + section);
  std::size_t pos = s0;
  while (true) {
    pos = xml.find("<DataArray", pos);
    if (pos == std::string::npos || pos > s1) throw std::runtime_error("no DataArray " + name);
    const std::size_t tag_end = xml.find('>', pos);
    const std::string tag = xml.substr(pos, tag_end - pos);
    if (tag.find("Name=\"" + name + "\"") != std::string::npos) {
      EXPECT_NE(tag.find("format=\"ascii\""), std::string::npos) << tag;
      const std::size_t body_end = xml.find("</DataArray>", tag_end);
      return xml.substr(tag_end + 1, body_end - tag_end - 1);
    }
    pos = tag_end;
  }
}

template <class T>
std::vector<T> parse_array(const std::string& xml, const std::string& section,
                           const std::string& name) {
  std::istringstream in(data_array_text(xml, section, name));
  std::vector<T> out;
  T v;
  while (in >> v) out.push_back(v);
  EXPECT_TRUE(in.eof()) << name << ": unparsed text";
  return out;
}

int attribute_int(const std::string& xml, const std::string& attr) {
  const std::size_t p = xml.find(attr + "=\"");
  if (p == std::string::npos) throw std::runtime_error("no attribute " + attr);
  return std::stoi(xml.substr(p + attr.size() + 2));
}

Vec3 quadratic_field(const Vec3& x) { return {x.x() * x.x(), x.x() * x.y(), x.z()}; }

/// BB coefficients of the quadratic field: vertex values, and on each edge
/// b_ij = 2 u(mid) - (u_i + u_j)/2.
Eigen::VectorXd quadratic_coefficients(const BBSpace& space, const TetMesh& mesh) {
  const int nv = mesh.num_vertices();
  Eigen::VectorXd b(3 * space.num_control_points());
  for (int i = 0; i < nv; ++i) b.segment<3>(3 * i) = quadratic_field(mesh.vertices[i]);
  for (std::size_t k = 0; k < space.edges.size(); ++k) {
    const Vec3& xa = mesh.vertices[space.edges[k][0]];
    const Vec3& xb = mesh.vertices[space.edges[k][1]];
    b.segment<3>(3 * (nv + k)) =
        2 * quadratic_field(0.5 * (xa + xb)) - 0.5 * (quadratic_field(xa) + quadratic_field(xb));
  }
  return b;
}

TetMesh test_mesh() { return box_mesh(Vec3(1.0, 0.7, 0.4), {2, 2, 1}, Vec3(0.3, -0.2, 0.1)); }

}  // namespace

// ---------------------------------------------------------------- AtomicFile

TEST(AtomicFile, CommitCreatesTheFileWithItsContent) {
  TempDir dir;
  const std::string path = (dir / "out.txt").string();
  {
    AtomicFile f(path);
    EXPECT_EQ(fs::path(f.temporary_path()).parent_path(), dir.path());
    f.stream() << "hello " << 42 << '\n';
    EXPECT_FALSE(fs::exists(path));  // nothing under the final name yet
    EXPECT_TRUE(fs::exists(f.temporary_path()));
    f.commit();
    EXPECT_FALSE(fs::exists(f.temporary_path()));
  }
  EXPECT_EQ(read_all(path), "hello 42\n");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.txt"});
}

TEST(AtomicFile, CommitReplacesAnExistingFile) {
  TempDir dir;
  const std::string path = (dir / "out.txt").string();
  write_file_atomically(path, "old contents, longer than the new\n");
  write_file_atomically(path, "new\n");
  EXPECT_EQ(read_all(path), "new\n");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.txt"});
}

TEST(AtomicFile, ExceptionBeforeCommitLeavesNothing) {
  TempDir dir;
  const std::string path = (dir / "out.txt").string();
  std::string tmp;
  try {
    AtomicFile f(path);
    tmp = f.temporary_path();
    f.stream() << "partial";
    throw std::runtime_error("simulated failure");
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "simulated failure");
  }
  EXPECT_FALSE(tmp.empty());
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(tmp));
  EXPECT_TRUE(dir.entries().empty());
}

TEST(AtomicFile, ExceptionBeforeCommitKeepsTheOldFile) {
  TempDir dir;
  const std::string path = (dir / "out.txt").string();
  write_file_atomically(path, "old\n");
  try {
    AtomicFile f(path);
    f.stream() << "half-written";
    throw std::runtime_error("crash");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(read_all(path), "old\n");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.txt"});
}

TEST(AtomicFile, MissingFolderThrowsNamingThePath) {
  TempDir dir;
  const std::string path = (dir / "no_such_folder" / "out.txt").string();
  try {
    AtomicFile f(path);
    f.stream() << "x";
    f.commit();
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  try {
    write_file_atomically(path, "x");
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_TRUE(dir.entries().empty());
}

TEST(AtomicFile, RenameFailureThrowsNamingThePathAndRemovesTheTemporary) {
  TempDir dir;
  // The target is a non-empty folder: the rename cannot replace it.
  fs::create_directories(dir / "target" / "inside");
  const std::string path = (dir / "target").string();
  AtomicFile f(path);
  f.stream() << "x";
  try {
    f.commit();
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(f.temporary_path()));
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"target"});
}

TEST(AtomicFile, CommitTwiceThrows) {
  TempDir dir;
  AtomicFile f((dir / "a.txt").string());
  f.commit();
  EXPECT_THROW(f.commit(), std::runtime_error);
  EXPECT_TRUE(fs::exists(dir / "a.txt"));
}

TEST(AtomicFile, TemporariesOfTheSameTargetDiffer) {
  TempDir dir;
  const std::string path = (dir / "a.txt").string();
  AtomicFile f1(path), f2(path);
  EXPECT_NE(f1.temporary_path(), f2.temporary_path());
}

// ------------------------------------------------------- bb_to_lagrange_nodes

TEST(BBToLagrange, MidpointFormulaReproducesAQuadraticField) {
  const TetMesh mesh = test_mesh();
  const BBSpace space = make_bb_space(mesh, 2);
  const Eigen::VectorXd b = quadratic_coefficients(space, mesh);
  const Eigen::VectorXd f = bb_to_lagrange_nodes(space, b);
  ASSERT_EQ(f.size(), b.size());
  for (int i = 0; i < space.num_control_points(); ++i) {
    const Vec3 exact = quadratic_field(space.rest_positions[i]);
    EXPECT_LT((f.segment<3>(3 * i) - exact).norm(), 1e-14) << "node " << i;
  }
}

TEST(BBToLagrange, LinearSpaceIsTheIdentityAndSizesAreChecked) {
  const TetMesh mesh = test_mesh();
  const BBSpace p1 = make_bb_space(mesh, 1);
  Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(3 * p1.num_control_points(), -1, 2);
  EXPECT_EQ(bb_to_lagrange_nodes(p1, b), b);
  EXPECT_THROW(bb_to_lagrange_nodes(p1, Eigen::VectorXd::Zero(5)), InputError);
}

// ------------------------------------------------------------------ write_vtu

TEST(WriteVtu, QuadraticTetsParseBackWithVtkNodeOrderAndMidpointValues) {
  TempDir dir;
  const TetMesh mesh = test_mesh();
  const BBSpace space = make_bb_space(mesh, 2);
  const int ncp = space.num_control_points(), ne = space.num_elements();
  const int nv = mesh.num_vertices();

  VtuFields fields;
  fields.displacement = quadratic_coefficients(space, mesh);
  fields.velocity = -3.0 * fields.displacement;
  for (int e = 0; e < ne; ++e) {
    fields.det_F.push_back(1.0 / 3.0 + e);
    fields.inverted.push_back(e % 2);
  }
  const std::string path = (dir / "frame.vtu").string();
  write_vtu(path, space, mesh, fields);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"frame.vtu"});
  const std::string xml = read_all(path);

  EXPECT_EQ(attribute_int(xml, "NumberOfPoints"), ncp);
  EXPECT_EQ(attribute_int(xml, "NumberOfCells"), ne);
  const auto points = parse_array<double>(xml, "Points", "Points");
  const auto conn = parse_array<long long>(xml, "Cells", "connectivity");
  const auto offsets = parse_array<long long>(xml, "Cells", "offsets");
  const auto types = parse_array<int>(xml, "Cells", "types");
  const auto disp = parse_array<double>(xml, "PointData", "displacement");
  const auto vel = parse_array<double>(xml, "PointData", "velocity");
  const auto detF = parse_array<double>(xml, "CellData", "det_F");
  const auto inv = parse_array<int>(xml, "CellData", "inverted");
  ASSERT_EQ(points.size(), 3u * ncp);
  ASSERT_EQ(conn.size(), 10u * ne);
  ASSERT_EQ(offsets.size(), static_cast<std::size_t>(ne));
  ASSERT_EQ(types.size(), static_cast<std::size_t>(ne));
  ASSERT_EQ(disp.size(), 3u * ncp);
  ASSERT_EQ(vel.size(), 3u * ncp);
  ASSERT_EQ(detF.size(), static_cast<std::size_t>(ne));
  ASSERT_EQ(inv.size(), static_cast<std::size_t>(ne));

  for (int e = 0; e < ne; ++e) {
    EXPECT_EQ(types[e], 24);
    EXPECT_EQ(offsets[e], 10LL * (e + 1));
    EXPECT_EQ(detF[e], fields.det_F[e]);  // %.17g round-trips exactly
    EXPECT_EQ(inv[e], fields.inverted[e]);
  }

  // VTK's quadratic tet: nodes 4..9 on edges 01, 12, 02, 03, 13, 23.
  constexpr int kVtkEdges[6][2] = {{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}};
  for (int e = 0; e < ne; ++e) {
    const long long* c = conn.data() + 10 * e;
    for (int k = 0; k < 4; ++k) EXPECT_EQ(c[k], mesh.tets[e][k]);
    for (int k = 0; k < 6; ++k) {
      const long long a = c[kVtkEdges[k][0]], b = c[kVtkEdges[k][1]];
      const long long node = c[4 + k];
      ASSERT_GE(node, nv);
      ASSERT_LT(node, ncp);
      const auto& edge = space.edges[node - nv];
      EXPECT_EQ(edge[0], std::min(a, b)) << "element " << e << " vtk edge node " << 4 + k;
      EXPECT_EQ(edge[1], std::max(a, b)) << "element " << e << " vtk edge node " << 4 + k;
    }
  }

  // Point data are the exact field at vertices and edge midpoints; the
  // points are the rest Lagrange nodes moved by it.
  for (int i = 0; i < ncp; ++i) {
    const Vec3 X = space.rest_positions[i];
    const Vec3 u = quadratic_field(X);
    for (int d = 0; d < 3; ++d) {
      EXPECT_NEAR(disp[3 * i + d], u[d], 1e-14) << "node " << i;
      EXPECT_NEAR(vel[3 * i + d], -3 * u[d], 1e-13) << "node " << i;
      EXPECT_NEAR(points[3 * i + d], X[d] + u[d], 1e-14) << "node " << i;
    }
  }
  // The midpoint node of each edge of each cell sits at the midpoint of its
  // corners in the rest shape.
  for (int e = 0; e < ne; ++e)
    for (int k = 0; k < 6; ++k) {
      const long long* c = conn.data() + 10 * e;
      const Vec3 mid = 0.5 * (space.rest_positions[c[kVtkEdges[k][0]]] +
                              space.rest_positions[c[kVtkEdges[k][1]]]);
      EXPECT_LT((space.rest_positions[c[4 + k]] - mid).norm(), 1e-15);
    }
}

TEST(WriteVtu, LinearTetsAreType10WithVertexPoints) {
  TempDir dir;
  const TetMesh mesh = test_mesh();
  const BBSpace space = make_bb_space(mesh, 1);
  VtuFields fields;
  fields.displacement = Eigen::VectorXd::Constant(3 * space.num_control_points(), 0.125);
  const std::string path = (dir / "p1.vtu").string();
  write_vtu(path, space, mesh, fields);
  const std::string xml = read_all(path);
  EXPECT_EQ(attribute_int(xml, "NumberOfPoints"), mesh.num_vertices());
  const auto points = parse_array<double>(xml, "Points", "Points");
  const auto conn = parse_array<long long>(xml, "Cells", "connectivity");
  const auto offsets = parse_array<long long>(xml, "Cells", "offsets");
  const auto types = parse_array<int>(xml, "Cells", "types");
  ASSERT_EQ(points.size(), 3u * mesh.num_vertices());
  ASSERT_EQ(conn.size(), 4u * mesh.num_tets());
  for (int e = 0; e < mesh.num_tets(); ++e) {
    EXPECT_EQ(types[e], 10);
    EXPECT_EQ(offsets[e], 4LL * (e + 1));
    for (int k = 0; k < 4; ++k) EXPECT_EQ(conn[4 * e + k], mesh.tets[e][k]);
  }
  for (int i = 0; i < mesh.num_vertices(); ++i)
    for (int d = 0; d < 3; ++d) EXPECT_EQ(points[3 * i + d], mesh.vertices[i][d] + 0.125);
  // Fields not given are not written.
  EXPECT_EQ(xml.find("velocity"), std::string::npos);
  EXPECT_EQ(xml.find("<CellData"), std::string::npos);
}

TEST(WriteVtu, NoFieldsWritesTheRestShape) {
  TempDir dir;
  const TetMesh mesh = test_mesh();
  const BBSpace space = make_bb_space(mesh, 2);
  const std::string path = (dir / "rest.vtu").string();
  write_vtu(path, space, mesh, VtuFields{});
  const std::string xml = read_all(path);
  const auto points = parse_array<double>(xml, "Points", "Points");
  ASSERT_EQ(points.size(), 3u * space.num_control_points());
  for (int i = 0; i < space.num_control_points(); ++i)
    for (int d = 0; d < 3; ++d) EXPECT_EQ(points[3 * i + d], space.rest_positions[i][d]);
  EXPECT_EQ(xml.find("<PointData"), std::string::npos);
}

TEST(WriteVtu, BadInputThrowsAndWritesNothing) {
  TempDir dir;
  const TetMesh mesh = test_mesh();
  const BBSpace space = make_bb_space(mesh, 2);
  const std::string path = (dir / "bad.vtu").string();
  VtuFields wrong_size;
  wrong_size.displacement = Eigen::VectorXd::Zero(7);
  EXPECT_THROW(write_vtu(path, space, mesh, wrong_size), InputError);
  VtuFields wrong_cells;
  wrong_cells.det_F.assign(space.num_elements() + 1, 1.0);
  EXPECT_THROW(write_vtu(path, space, mesh, wrong_cells), InputError);
  VtuFields nan;
  nan.velocity = Eigen::VectorXd::Zero(3 * space.num_control_points());
  nan.velocity[5] = std::numeric_limits<double>::quiet_NaN();
  try {
    write_vtu(path, space, mesh, nan);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("velocity"), std::string::npos) << e.what();
  }
  const BBSpace other = make_bb_space(box_mesh(Vec3(1, 1, 1), {1, 1, 1}), 2);
  EXPECT_THROW(write_vtu(path, other, mesh, VtuFields{}), InputError);
  EXPECT_TRUE(dir.entries().empty());
  EXPECT_THROW(write_vtu((dir / "missing" / "f.vtu").string(), space, mesh, VtuFields{}),
               std::runtime_error);
}

// ------------------------------------------------------------------ write_pvd

TEST(WritePvd, ListsTimesAndRelativeFiles) {
  TempDir dir;
  const std::string path = (dir / "series.pvd").string();
  write_pvd(path, {{0.0, "frames/frame_00000.vtu"},
                   {0.1, "frames/frame_00001.vtu"},
                   {1.0 / 3.0, "frames/frame_00002.vtu"},
                   {0.5, (dir / "frames" / "frame_00003.vtu").string()}});
  const std::string xml = read_all(path);
  EXPECT_NE(xml.find("<VTKFile type=\"Collection\""), std::string::npos);
  std::vector<std::pair<std::string, std::string>> sets;
  for (std::size_t p = xml.find("<DataSet"); p != std::string::npos;
       p = xml.find("<DataSet", p + 1)) {
    const std::string tag = xml.substr(p, xml.find("/>", p) - p);
    const auto attr = [&](const std::string& name) {
      const std::size_t a = tag.find(name + "=\"") + name.size() + 2;
      return tag.substr(a, tag.find('"', a) - a);
    };
    sets.emplace_back(attr("timestep"), attr("file"));
  }
  ASSERT_EQ(sets.size(), 4u);
  EXPECT_EQ(std::stod(sets[0].first), 0.0);
  EXPECT_EQ(std::stod(sets[1].first), 0.1);
  EXPECT_EQ(std::stod(sets[2].first), 1.0 / 3.0);  // full precision
  EXPECT_EQ(std::stod(sets[3].first), 0.5);
  EXPECT_EQ(sets[0].second, "frames/frame_00000.vtu");
  EXPECT_EQ(sets[1].second, "frames/frame_00001.vtu");
  EXPECT_EQ(sets[2].second, "frames/frame_00002.vtu");
  EXPECT_EQ(sets[3].second, "frames/frame_00003.vtu");  // made relative
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"series.pvd"});
}

TEST(WritePvd, EmptySeriesAndEscaping) {
  TempDir dir;
  const std::string path = (dir / "series.pvd").string();
  write_pvd(path, {});
  EXPECT_NE(read_all(path).find("<Collection>"), std::string::npos);
  write_pvd(path, {{2.0, "a&b.vtu"}});
  EXPECT_NE(read_all(path).find("file=\"a&amp;b.vtu\""), std::string::npos);
  EXPECT_THROW(write_pvd(path, {{std::numeric_limits<double>::infinity(), "x.vtu"}}),
               std::runtime_error);
}
