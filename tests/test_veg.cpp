// The VegaFEM .veg reader: a hand-written file read back entry by entry
// (vertices, tets, materials, sets, regions, includes), one malformed input
// per rule with the file and line of its message, and the file's regions
// applied per element by make_model, checked against the closed-form Lame
// parameters of each material.
#include <bbfem/fem/material_regions.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/mesh/mesh_io.hpp>
#include <bbfem/mesh/veg_file.hpp>
#include <bbfem/util/error.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace bbfem;

// Two positively oriented tets sharing the face (2, 3, 4), written the ways
// VegaFEM's files are: comments, blank lines, commas or blanks between
// fields, keywords in either case, a trailing comma in a set.
const std::string kTwoTets = R"(# two tets
*VERTICES
5 3 0 0
1 0 0 0
2, 1, 0, 0
3 0 1 0   # a comment after an entry
4 0 0 1
5 1 1 1

*ELEMENTS
TET
2 4 0
1 1 2 3 4
2 2 3 4 5

*MATERIAL rubber
ENU, 1100, 1e6, 0.45
*material steel
ENU, 7800, 2e11, 0.3

*SET outer
2,
*REGION
allElements, rubber
*REGION
outer, steel
)";

VegFile read_text(const std::string& text, std::vector<std::string>* warnings = nullptr) {
  std::istringstream in(text);
  return read_veg(in, "x.veg", "", warnings);
}

// The message of reading `text`, or "" when it reads.
std::string error_of(const std::string& text) {
  try {
    read_text(text);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Veg, HandWrittenFileReadsEntryByEntry) {
  std::vector<std::string> warnings;
  const VegFile f = read_text(kTwoTets, &warnings);
  EXPECT_TRUE(warnings.empty());
  ASSERT_EQ(f.mesh.num_vertices(), 5);
  EXPECT_EQ(f.mesh.vertices[1], Vec3(1, 0, 0));
  EXPECT_EQ(f.mesh.vertices[4], Vec3(1, 1, 1));
  ASSERT_EQ(f.mesh.num_tets(), 2);
  EXPECT_EQ(f.mesh.tets[0], (Tet{0, 1, 2, 3}));  // 1-based in the file
  EXPECT_EQ(f.mesh.tets[1], (Tet{1, 2, 3, 4}));
  ASSERT_EQ(f.materials.size(), 2u);
  EXPECT_EQ(f.materials[0].name, "rubber");
  EXPECT_EQ(f.materials[0].density, 1100);  // ENU: density first, then E, nu
  EXPECT_EQ(f.materials[0].young, 1e6);
  EXPECT_EQ(f.materials[0].poisson, 0.45);
  EXPECT_EQ(f.materials[1].name, "steel");
  EXPECT_EQ(f.materials[1].young, 2e11);
  ASSERT_EQ(f.sets.size(), 2u);
  EXPECT_EQ(f.sets[0].name, "allElements");
  EXPECT_EQ(f.sets[0].elements, (std::vector<int>{0, 1}));
  EXPECT_EQ(f.sets[1].name, "outer");
  EXPECT_EQ(f.sets[1].elements, (std::vector<int>{1}));
  ASSERT_EQ(f.regions.size(), 2u);
  EXPECT_EQ(f.regions[0].set, "allElements");
  EXPECT_EQ(f.regions[0].material, "rubber");
  EXPECT_EQ(f.regions[1].set, "outer");
  EXPECT_EQ(f.regions[1].material, "steel");
}

TEST(Veg, SetsSpanLinesAndRepeatsCountOnce) {
  const std::string text = kTwoTets.substr(0, kTwoTets.find("*MATERIAL")) + "*SET both\n2, 1,\n1\n2\n";
  const VegFile f = read_text(text);
  ASSERT_NE(f.find_set("both"), nullptr);
  EXPECT_EQ(f.find_set("both")->elements, (std::vector<int>{0, 1}));
  EXPECT_TRUE(f.regions.empty());
  EXPECT_EQ(f.find_material("rubber"), nullptr);
}

TEST(Veg, NegativelyOrientedTetsAreTurnedOverWithOneWarning) {
  std::string text = kTwoTets;
  text.replace(text.find("1 1 2 3 4"), 9, "1 1 3 2 4");
  std::vector<std::string> warnings;
  const VegFile f = read_text(text, &warnings);
  EXPECT_EQ(f.mesh.tets[0], (Tet{0, 2, 3, 1}));
  EXPECT_GT(tet_volume(f.mesh, 0), 0);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0], "x.veg:10: warning: 1 element was negatively oriented and reoriented (corners 3 and 4 swapped)");
}

TEST(Veg, IncludesAreReadInPlaceRelativeToTheIncludingFile) {
  const auto dir = bbfem_test::scratch_dir("veg");
  std::filesystem::create_directories(dir / "parts");
  const std::string head = kTwoTets.substr(0, kTwoTets.find("*MATERIAL"));
  std::ofstream(dir / "main.veg") << head << "*INCLUDE parts/materials.veg\n*REGION\nallElements, soft\n";
  std::ofstream(dir / "parts" / "materials.veg") << "*INCLUDE more.veg\n*MATERIAL soft\nENU, 1, 2, 0.1\n";
  std::ofstream(dir / "parts" / "more.veg") << "# nothing but a set\n*SET first\n1\n";
  const VegFile f = read_veg((dir / "main.veg").string());
  ASSERT_EQ(f.materials.size(), 1u);
  EXPECT_EQ(f.materials[0].young, 2);
  ASSERT_NE(f.find_set("first"), nullptr);
  EXPECT_EQ(f.find_set("first")->elements, (std::vector<int>{0}));
  ASSERT_EQ(f.regions.size(), 1u);
  // read_mesh takes the mesh only.
  EXPECT_EQ(read_mesh((dir / "main.veg").string()).num_tets(), 2);

  // Messages name the included file and its own line.
  std::ofstream(dir / "parts" / "more.veg") << "# a bad set\n*SET first\n3\n";
  try {
    read_veg((dir / "main.veg").string());
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "parts" / "more.veg").string() + ":3: set first names element 3, out of "
                                                                              "range [1, 2]");
  }
  // A file that includes itself stops at the depth limit.
  std::ofstream(dir / "loop.veg") << "*INCLUDE loop.veg\n";
  try {
    read_veg((dir / "loop.veg").string());
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("loop.veg:1: *INCLUDE nested more than 16 deep"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}

// Truncations and single-byte changes of the hand-written file: each is read
// or refused with one line "x.veg:<line>: ..." (never a crash, never another
// exception type), and what is read passes validate_mesh.
TEST(Veg, DamagedFilesAreReadOrRefusedWithOneLine) {
  const std::string bytes = "\n\r\t ,#*-+.0123456789eETtX";
  std::mt19937 random(7);
  int refused = 0, read = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text = kTwoTets;
    if (trial < 300) {
      text.resize(random() % text.size());
    } else {
      for (int k = 0; k < 1 + trial % 3; ++k) text[random() % text.size()] = bytes[random() % bytes.size()];
    }
    try {
      const VegFile f = read_text(text);
      validate_mesh(f.mesh, "x.veg");
      ++read;
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind("x.veg:", 0), 0u) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
      ++refused;
    }
  }
  EXPECT_GT(refused, 1000);
  EXPECT_GT(read, 100);
}

// kTwoTets with the text `from` replaced by `to` (which must be there).
std::string with(const std::string& from, const std::string& to) {
  std::string text = kTwoTets;
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

struct Bad {
  const char* name;
  std::string text;
  std::string message;  // the whole message
};

class VegMalformed : public testing::TestWithParam<Bad> {};

TEST_P(VegMalformed, NamesTheFileAndLine) { EXPECT_EQ(error_of(GetParam().text), GetParam().message); }

const std::vector<Bad> kBad = {
    {"count_not_a_number", with("5 3 0 0", "five 3 0 0"),
     "x.veg:3: expected an integer for the number of vertices, found 'five'"},
    {"count_zero", with("5 3 0 0", "0 3 0 0"), "x.veg:3: the number of vertices 0 is out of range [1, 2147483647]"},
    {"dimension_2", with("5 3 0 0", "5 2 0 0"), "x.veg:3: the dimension is 2, expected 3"},
    {"count_too_large", with("5 3 0 0", "6 3 0 0"),
     "x.veg:10: *VERTICES lists 5 of its 6 vertices (section at line 2)"},
    {"count_too_small", with("5 3 0 0", "4 3 0 0"), "x.veg:8: more vertices than the count 4"},
    {"vertex_out_of_sequence", with("4 0 0 1", "7 0 0 1"),
     "x.veg:7: vertex number 7 out of sequence, expected 4 (.veg numbers vertices from 1)"},
    {"vertex_short", with("4 0 0 1", "4 0 0"), "x.veg:7: vertex line has 3 fields, expected 4 (number x y z)"},
    {"coordinate_nan", with("4 0 0 1", "4 0 nan 1"),
     "x.veg:7: expected a finite number for coordinate y of vertex 4, found 'nan'"},
    {"hex_elements", with("TET", "CUBIC"),
     "x.veg:11: element type 'CUBIC' is not supported (only TET: tetrahedral meshes)"},
    {"no_element_type", with("TET\n", ""), "x.veg:11: *ELEMENTS needs its element type line (TET) before the count line"},
    {"argument_after_vertices", with("*VERTICES", "*VERTICES 5"),
     "x.veg:2: unexpected '5' after *VERTICES (its entries go on the next lines)"},
    {"eight_vertices_per_element", with("2 4 0", "2 8 0"),
     "x.veg:12: the number of vertices per element is 8, expected 4 (only tetrahedral meshes are read)"},
    {"element_index_zero", with("1 1 2 3 4", "1 0 2 3 4"), "x.veg:13: element 1 names vertex 0, out of range [1, 5]"},
    {"element_index_past_end", with("2 2 3 4 5", "2 2 3 4 6"),
     "x.veg:14: element 2 names vertex 6, out of range [1, 5]"},
    {"element_fields", with("2 2 3 4 5", "2 2 3 4 5 6"),
     "x.veg:14: element line has 6 fields, expected 5 (number v1 v2 v3 v4)"},
    {"elements_short", with("2 4 0", "3 4 0"), "x.veg:16: *ELEMENTS lists 2 of its 3 elements (section at line 10)"},
    {"flat_element", with("5 1 1 1", "5 0.5 0.5 0"), "x.veg:14: element 2 has zero volume (signed volume 0)"},
    {"unknown_section", with("*SET outer", "*NSET outer"),
     "x.veg:21: unknown section '*NSET' (expected *VERTICES, *ELEMENTS, *MATERIAL, *SET, *REGION or *INCLUDE)"},
    {"data_outside_a_section", "# nothing yet\n1 2 3\n",
     "x.veg:2: data outside a section: '1' (expected a keyword line: *VERTICES, *ELEMENTS, *MATERIAL, *SET, *REGION "
     "or *INCLUDE)"},
    {"elements_before_vertices", "*ELEMENTS\nTET\n", "x.veg:1: *ELEMENTS before *VERTICES"},
    {"no_elements", "*VERTICES\n1\n1 0 0 0\n", "x.veg:1: no *ELEMENTS section"},
    {"material_type", with("ENU, 7800, 2e11, 0.3", "MOONEYRIVLIN, 1, 2, 3, 4"),
     "x.veg:19: material type 'MOONEYRIVLIN' is not supported (expected ENU, density, E, nu)"},
    {"material_poisson", with("ENU, 7800, 2e11, 0.3", "ENU, 7800, 2e11, 0.5"),
     "x.veg:19: the Poisson ratio of material steel must be in (-1, 0.5), got 0.5"},
    {"material_no_line", with("ENU, 7800, 2e11, 0.3\n", ""),
     "x.veg:20: *MATERIAL steel has no parameter line (section at line 18)"},
    {"material_duplicate", with("*material steel", "*MATERIAL rubber"), "x.veg:18: a second material named 'rubber'"},
    {"set_index_out_of_range", with("2,\n*REGION", "2, 3\n*REGION"),
     "x.veg:22: set outer names element 3, out of range [1, 2]"},
    {"set_before_elements", with("*ELEMENTS", "*SET early\n1\n*ELEMENTS"),
     "x.veg:10: *SET before *ELEMENTS (element numbers are checked against the element count)"},
    {"set_duplicate", with("2,\n*REGION", "2,\n*SET outer\n1\n*REGION"), "x.veg:23: a second set named 'outer'"},
    {"region_missing_set", with("outer, steel", "inner, steel"),
     "x.veg:26: region names set 'inner', which no *SET defines (sets: allElements, outer)"},
    {"region_missing_material", with("outer, steel", "outer, wood"),
     "x.veg:26: region names material 'wood', which no *MATERIAL defines (materials: rubber, steel)"},
    {"region_fields", with("outer, steel", "outer"), "x.veg:26: region line has 1 field, expected 2 (<set>, <material>)"},
    {"include_missing", with("*SET outer", "*INCLUDE nowhere.veg\n*SET outer"),
     "x.veg:21: cannot open included file 'nowhere.veg': No such file or directory"},
};

INSTANTIATE_TEST_SUITE_P(Rules, VegMalformed, testing::ValuesIn(kBad),
                         [](const testing::TestParamInfo<Bad>& info) { return info.param.name; });

// The file's regions, as make_model applies them: each element gets its
// material's density and the Lame parameters of its E and nu,
// lambda = E nu / ((1 + nu)(1 - 2 nu)), mu = E / (2 (1 + nu)).
// Found by fuzz_veg: a line of separators only read past the end of its
// (empty) field list.
TEST(Veg, LinesOfSeparatorsOnlyHoldNoEntry) {
  EXPECT_EQ(error_of(","), "x.veg:1: no *VERTICES section");
  const VegFile file = read_text(with("*SET outer\n", "*SET outer\n,\n , ,\n"));
  ASSERT_NE(file.find_set("outer"), nullptr);
  EXPECT_EQ(file.find_set("outer")->elements, std::vector<int>{1});
}

TEST(VegRegions, EachElementGetsItsMaterial) {
  const VegFile f = read_veg(std::string(BBFEM_SOURCE_DIR) + "/examples/scenes/two_material_bar.veg");
  ASSERT_EQ(f.mesh.num_tets(), 48);
  MaterialSpec material;
  material.young = 123;  // covered everywhere by allElements, so never used
  material.regions = veg_material_regions(f);
  ASSERT_EQ(material.regions.size(), 2u);
  const Model m = make_model(f.mesh, 2, material, {});
  const auto lame = [](double E, double nu) {
    return Lame{E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))};
  };
  const Lame stiff = lame(2e7, 0), soft = lame(5e6, 0);
  for (int e = 0; e < m.mesh.num_tets(); ++e) {
    const bool right = tet_corners(m.mesh, e).row(0).mean() > 0.5;  // the soft set is the cells with x > 0.5
    EXPECT_DOUBLE_EQ(m.elements[e].lame.mu, right ? soft.mu : stiff.mu) << e;
    EXPECT_DOUBLE_EQ(m.elements[e].lame.lambda, right ? soft.lambda : stiff.lambda) << e;
    EXPECT_EQ(m.elements[e].density, right ? 500 : 1000) << e;
  }
}

TEST(VegRegions, ElementListsAndBoxesApplyInOrder) {
  const TetMesh mesh = box_mesh(Vec3(1, 1, 1), {2, 1, 1});  // 12 tets, cell 0 first
  MaterialSpec material;
  material.young = 1e6;
  material.poisson = 0.25;
  MaterialRegion all_left;  // a box holding the left cell's 6 centroids
  all_left.box = {Vec3(0, 0, 0), Vec3(0.5, 1, 1)};
  all_left.young = 2e6;
  MaterialRegion some;  // elements 1 and 7, after the box: it wins for element 1
  some.elements = std::vector<int>{1, 7};
  some.young = 3e6;
  some.density = 10;
  material.regions = {all_left, some};
  const Model m = make_model(mesh, 1, material, {});
  for (int e = 0; e < 12; ++e) {
    const double E = (e == 1 || e == 7) ? 3e6 : e < 6 ? 2e6 : 1e6;
    EXPECT_DOUBLE_EQ(m.elements[e].lame.mu, E / (2 * 1.25)) << e;
    EXPECT_EQ(m.elements[e].density, (e == 1 || e == 7) ? 10 : 1000) << e;
  }
}

std::string region_error(std::vector<MaterialRegion> regions, const VegFile* veg, int num_tets) {
  try {
    resolve_element_sets(regions, veg, num_tets, "s.json", "m.veg");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(VegRegions, SetNamesResolveAgainstTheFile) {
  const VegFile f = read_text(kTwoTets);
  std::vector<MaterialRegion> regions(1);
  regions[0].element_set = "outer";
  resolve_element_sets(regions, &f, f.mesh.num_tets(), "s.json", "m.veg");
  ASSERT_TRUE(regions[0].elements.has_value());
  EXPECT_EQ(*regions[0].elements, (std::vector<int>{1}));

  MaterialRegion named;
  named.element_set = "inner";
  EXPECT_EQ(region_error({named}, &f, 2),
            "s.json: material.regions[0].elements: m.veg has no element set 'inner' (its sets: allElements, outer)");
  EXPECT_EQ(region_error({named}, nullptr, 2),
            "s.json: material.regions[0].elements: element set 'inner' needs a .veg mesh file, and m.veg is none; "
            "give element indices instead");
  MaterialRegion listed;
  listed.elements = std::vector<int>{0, 2};
  EXPECT_EQ(region_error({MaterialRegion{}, listed}, &f, 2),
            "s.json: material.regions[1].elements[1]: element 2 is out of range [0, 1] (m.veg has 2 elements)");
  // make_model's own guard, for a library user who skips resolve_element_sets.
  MaterialSpec material;
  material.regions = {named};
  try {
    make_model(f.mesh, 1, material, {}, "lib");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "lib: material.regions[0].elements: element set 'inner' is not resolved into elements");
  }
}

}  // namespace
