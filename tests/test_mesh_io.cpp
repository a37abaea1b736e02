// The medit reader and writer: exact round trips, atomic writes, the valid
// files of tests/data/good and the malformed corpus of tests/data/malformed,
// each with the one-line "<file>:<line>: ..." message it must produce.
#include "mesh_io.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using bbfem::TetMesh;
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

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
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

std::vector<std::string> mesh_files_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().extension() == ".mesh") names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// An empty folder of its own for one test, removed with its content after.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("bbfem_mesh_io_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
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

// ------------------------------------------------------------ writing

TEST(MeshIo, BoxRoundTripsExactly) {
  const TetMesh mesh = bbfem::box_mesh(Vec3(1, 0.5, 0.25), {3, 2, 2});
  std::ostringstream out;
  bbfem::write_medit(mesh, out);
  expect_identical(mesh, read_text(out.str()));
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
    std::ostringstream out;
    bbfem::write_medit(*mesh, out);
    expect_identical(*mesh, read_text(out.str()));
  }
}

TEST(MeshIo, WriterUsesTheDocumentedLayout) {
  TetMesh mesh;
  mesh.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 0.1)};
  mesh.tets = {{0, 1, 2, 3}};
  std::ostringstream out;
  bbfem::write_medit(mesh, out);
  EXPECT_EQ(out.str(),
            "MeshVersionFormatted 2\nDimension 3\nVertices\n4\n"
            " 0 0 0 0\n 1 0 0 0\n 0 1 0 0\n 0 0 0.10000000000000001 0\n"
            "Tetrahedra\n1\n 1 2 3 4 0\nEnd\n");
}

TEST(MeshIo, WriteMeshLeavesNoTemporaryAndReadsBack) {
  const TempDir dir;
  const std::string path = (dir.path() / "box.mesh").string();
  const TetMesh mesh = bbfem::box_mesh(Vec3(1, 0.5, 0.25), {3, 2, 2});
  bbfem::write_mesh(mesh, path);
  EXPECT_EQ(dir.files(), std::vector<std::string>{"box.mesh"});
  expect_identical(mesh, bbfem::read_mesh(path));

  // Replacing an existing file goes through the same rename.
  const TetMesh smaller = bbfem::box_mesh(Vec3(1, 1, 1), {1, 1, 1});
  bbfem::write_mesh(smaller, path);
  EXPECT_EQ(dir.files(), std::vector<std::string>{"box.mesh"});
  expect_identical(smaller, bbfem::read_mesh(path));
}

TEST(MeshIo, WriteMeshFailureNamesThePathAndLeavesNothing) {
  const TempDir dir;
  const std::string path = (dir.path() / "no_such_folder" / "box.mesh").string();
  const std::string message =
      error_of([&] { bbfem::write_mesh(bbfem::box_mesh(Vec3(1, 1, 1), {1, 1, 1}), path); });
  EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
  EXPECT_TRUE(dir.files().empty());
}

// ------------------------------------------------------------ file names

TEST(MeshIo, OtherExtensionsAreRejected) {
  EXPECT_EQ(error_of([] { bbfem::read_mesh("model.vtk"); }),
            "model.vtk: unsupported mesh format '.vtk' (expected .mesh)");
  EXPECT_EQ(error_of([] { bbfem::read_mesh("model.meshb"); }),
            "model.meshb: unsupported mesh format '.meshb' (expected .mesh)");
  EXPECT_EQ(error_of([] { bbfem::write_mesh(TetMesh{}, "model.msh"); }),
            "model.msh: unsupported mesh format '.msh' (expected .mesh)");
  EXPECT_NE(error_of([] { bbfem::read_mesh("model"); }).find("model: unsupported mesh format"),
            std::string::npos);
}

TEST(MeshIo, ExtensionIsCaseInsensitive) {
  const TempDir dir;
  const std::string path = (dir.path() / "BOX.MESH").string();
  bbfem::write_mesh(bbfem::box_mesh(Vec3(1, 1, 1), {1, 1, 1}), path);
  EXPECT_EQ(bbfem::read_mesh(path).num_tets(), 6);
}

TEST(MeshIo, MissingFileNamesThePath) {
  const std::string path = (kDataDir / "no_such_file.mesh").string();
  const std::string message = error_of([&] { bbfem::read_mesh(path); });
  EXPECT_EQ(message, path + ": cannot open: No such file or directory");
}

// ------------------------------------------------------------ valid files

struct GoodFile {
  const char* name;
  int vertices;
  int tets;
};

const GoodFile kGoodFiles[] = {
    {"cube_commented.mesh", 8, 6},   // comments, blank lines, tabs, trailing spaces
    {"crlf_lowercase.mesh", 4, 1},   // CRLF, version 1, "dimension\n3", '+', exponents
    {"extra_sections.mesh", 12, 12}, // skipped sections, counts on either line, no End
    {"single_line.mesh", 4, 1},      // the whole file on one line
};

TEST(GoodFiles, ReadWithTheExpectedCounts) {
  for (const GoodFile& file : kGoodFiles) {
    SCOPED_TRACE(file.name);
    const TetMesh mesh = bbfem::read_mesh((kDataDir / "good" / file.name).string());
    EXPECT_EQ(mesh.num_vertices(), file.vertices);
    EXPECT_EQ(mesh.num_tets(), file.tets);
  }
}

TEST(GoodFiles, EveryFileIsListed) {
  std::vector<std::string> listed;
  for (const GoodFile& file : kGoodFiles) listed.push_back(file.name);
  std::sort(listed.begin(), listed.end());
  EXPECT_EQ(mesh_files_in(kDataDir / "good"), listed);
}

TEST(GoodFiles, ReadTheSameWithCrlfLineEndings) {
  for (const GoodFile& file : kGoodFiles) {
    SCOPED_TRACE(file.name);
    const std::string text = read_file(kDataDir / "good" / file.name);
    expect_identical(read_text(text), read_text(to_crlf(text)));
  }
}

TEST(GoodFiles, CrlfFileReallyHasCrlf) {
  // Guards the corpus against an editor or checkout that normalises endings.
  EXPECT_NE(read_file(kDataDir / "good" / "crlf_lowercase.mesh").find("\r\n"), std::string::npos);
  EXPECT_NE(read_file(kDataDir / "malformed" / "crlf_nan_coordinate.mesh").find("\r\n"),
            std::string::npos);
}

TEST(GoodFiles, CubeHasTheExpectedGeometry) {
  const TetMesh mesh = bbfem::read_mesh((kDataDir / "good" / "cube_commented.mesh").string());
  expect_identical(bbfem::box_mesh(Vec3(1, 1, 1), {1, 1, 1}), mesh);
}

// ------------------------------------------------------------ malformed files

struct MalformedFile {
  const char* name;
  const char* message;  // expected part of the error, from the file name on
};

// One entry per file of tests/data/malformed (checked below). The message is
// matched from the file name on, so the line number is checked too.
const MalformedFile kMalformedFiles[] = {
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
};

class Malformed : public ::testing::TestWithParam<MalformedFile> {};

TEST_P(Malformed, FailsWithALocatedOneLineMessage) {
  const std::string path = (kDataDir / "malformed" / GetParam().name).string();
  ASSERT_TRUE(fs::exists(path)) << path;
  const std::string message = error_of([&] { bbfem::read_mesh(path); });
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
  std::set<std::string> expected;
  for (const MalformedFile& file : kMalformedFiles)
    EXPECT_TRUE(expected.insert(file.name).second) << "listed twice: " << file.name;
  for (const std::string& name : mesh_files_in(kDataDir / "malformed"))
    EXPECT_EQ(expected.count(name), 1u) << "no expected message for malformed/" << name;
  EXPECT_GE(expected.size(), 12u);
}

// ------------------------------------------------------------ reader details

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

// Whatever is wrong, the reader throws std::runtime_error with one
// "test.mesh:<line>: " line, and nothing else escapes.
void expect_clean_failure_or_mesh(const std::string& text) {
  try {
    read_text(text);
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    const std::size_t colon = message.find(':', std::strlen("test.mesh:"));
    ASSERT_EQ(message.rfind("test.mesh:", 0), 0u) << message;
    ASSERT_NE(colon, std::string::npos) << message;
    const std::string line = message.substr(std::strlen("test.mesh:"), colon - std::strlen("test.mesh:"));
    EXPECT_FALSE(line.empty()) << message;
    EXPECT_TRUE(std::all_of(line.begin(), line.end(), ::isdigit)) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  } catch (...) {
    ADD_FAILURE() << "not a std::runtime_error for input:\n" << text;
  }
}

TEST(ReadMedit, EveryTruncationAndByteChangeFailsCleanly) {
  const std::string text = read_file(kDataDir / "good" / "extra_sections.mesh");
  for (std::size_t n = 0; n <= text.size(); ++n) expect_clean_failure_or_mesh(text.substr(0, n));
  for (std::size_t i = 0; i < text.size(); ++i) {
    for (const char c : {'x', '\0', '-', '9', '\n', '#', '\xff'}) {
      std::string changed = text;
      changed[i] = c;
      expect_clean_failure_or_mesh(changed);
    }
  }
}

}  // namespace
