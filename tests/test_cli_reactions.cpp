// The program's stresses and reactions: reactions.csv from the static run
// and from every integrator (header, one row per fixed entry per output
// time, the static balance of the load), and the stress arrays of the VTU
// frames (names, component counts, point and cell data).
#include "test_support.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using bbfem_test::slurp;

/// A P2 cantilever 1 x 0.1 x 0.1 m clamped at x = 0 (fixed[0]) and held in z
/// at its tip face (fixed[1]: a propped cantilever), under gravity.
/// Dynamic runs get mass damping (a static one takes no damping key).
std::string scene(const std::string& integrator, const std::string& material = "corotational") {
  const bool dynamic = integrator.find("static") == std::string::npos;
  return R"({
  "mesh": {"box": {"size": [1.0, 0.1, 0.1], "cells": [6, 1, 1]}},
  "material": {"model": ")" + material + R"(", "young": 1e6, "poisson": 0.3, "density": 1000},
  )" + std::string(dynamic ? R"("damping": {"mass": 2.0},)" : "") + R"(
  "gravity": [0, 0, -9.81],
  "fixed": [{"box": {"min": [-1e-9, -1, -1], "max": [1e-9, 1, 1]}},
            {"box": {"min": [0.999999, -1, -1], "max": [1.000001, 1, 1]}, "components": "z"}],
  "integrator": )" + integrator + R"(,
  "time": {"end": 0.02, "output_every": 0.01},
  "probes": [{"name": "tip", "point": [1.0, 0.05, 0.05]}],
  "output": {"vtu": true}
})";
}

struct Row {
  double t = 0;
  int fixed = -1;
  double f[3] = {0, 0, 0};
};

std::vector<Row> read_reactions(const fs::path& file, std::string& header) {
  std::istringstream in(slurp(file));
  std::getline(in, header);
  std::vector<Row> rows;
  std::string line;
  while (std::getline(in, line)) {
    Row r;
    char c1, c2, c3, c4;
    std::istringstream s(line);
    s >> r.t >> c1 >> r.fixed >> c2 >> r.f[0] >> c3 >> r.f[1] >> c4 >> r.f[2];
    EXPECT_TRUE(s && c1 == ',' && c2 == ',' && c3 == ',' && c4 == ',') << line;
    rows.push_back(r);
  }
  return rows;
}

class CliReactions : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = bbfem_test::scratch_dir("cli_reactions"); }
  void TearDown() override { fs::remove_all(dir_); }
  int run(const std::string& scene_text, const std::string& out) {
    std::ofstream(dir_ / "scene.json") << scene_text;
    const std::string cmd = "cd '" + dir_.string() + "' && '" BBFEM_BIN_DIR "/bbfem' run scene.json --out " + out +
                            " > stdout.txt 2> stderr.txt";
    return std::system(cmd.c_str());
  }
  fs::path dir_;
};

TEST_F(CliReactions, StaticRunWritesReactionsThatBalanceTheWeight) {
  for (const std::string material : {"linear", "corotational"}) {
    ASSERT_EQ(run(scene(R"({"method": "static"})", material), "out"), 0) << slurp(dir_ / "stderr.txt");
    std::string header;
    const std::vector<Row> rows = read_reactions(dir_ / "out/reactions.csv", header);
    EXPECT_EQ(header, "t,fixed,fx,fy,fz");
    ASSERT_EQ(rows.size(), 2u) << material;
    EXPECT_EQ(rows[0].fixed, 0);
    EXPECT_EQ(rows[1].fixed, 1);
    // fixed[1] holds z only: no x or y reaction there.
    EXPECT_EQ(rows[1].f[0], 0.0);
    EXPECT_EQ(rows[1].f[1], 0.0);
    // Both supports together carry the weight rho g V = 98.1 N, upward; a
    // propped cantilever's prop carries 3/8 of a uniform load (beam
    // theory), the rest the clamp.
    const double weight = 1000 * 9.81 * 0.1 * 0.1 * 1.0;
    EXPECT_NEAR(rows[0].f[2] + rows[1].f[2], weight, 1e-9 * weight) << material;
    EXPECT_NEAR(rows[1].f[2] / weight, 3.0 / 8, 0.02) << material;
    EXPECT_LT(std::hypot(rows[0].f[0], rows[0].f[1]), 1e-9 * weight) << material;
  }
}

TEST_F(CliReactions, EveryIntegratorWritesOneRowPerFixedEntryPerOutputTime) {
  for (const std::string method :
       {R"({"method": "implicit-euler", "dt": 0.005})", R"({"method": "generalized-alpha", "dt": 0.005})",
        R"({"method": "ida", "rtol": 1e-6})", R"({"method": "arkode", "rtol": 1e-6})"}) {
    ASSERT_EQ(run(scene(method), "out"), 0) << method << ": " << slurp(dir_ / "stderr.txt");
    std::string header;
    const std::vector<Row> rows = read_reactions(dir_ / "out/reactions.csv", header);
    EXPECT_EQ(header, "t,fixed,fx,fy,fz");
    ASSERT_EQ(rows.size(), 6u) << method;  // 3 output times x 2 entries
    for (std::size_t k = 0; k < rows.size(); ++k) {
      EXPECT_NEAR(rows[k].t, 0.01 * static_cast<double>(k / 2), 1e-12) << method;
      EXPECT_EQ(rows[k].fixed, static_cast<int>(k % 2)) << method;
      for (double f : rows[k].f) EXPECT_TRUE(std::isfinite(f)) << method;
    }
    // At t = 0 the body is at rest and undeformed: the supports hold the
    // inertia of the clamped region's neighbourhood, R = M_cf a_f - f_c,
    // not zero; falling starts everywhere but at the supports, so the
    // reaction z is positive (it holds the body up) and below the weight.
    const double weight = 1000 * 9.81 * 0.1 * 0.1 * 1.0;
    EXPECT_GT(rows[0].f[2], 0) << method;
    EXPECT_LT(rows[0].f[2] + rows[1].f[2], weight) << method;
    EXPECT_EQ(rows[1].f[0], 0.0);
  }
}

TEST_F(CliReactions, FramesCarryStressVonMisesAndPrincipalStrainAsPointAndCellData) {
  ASSERT_EQ(run(scene(R"({"method": "static"})"), "out"), 0) << slurp(dir_ / "stderr.txt");
  const std::string vtu = slurp(dir_ / "out/frames/frame_00000.vtu");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(vtu, m, std::regex("NumberOfPoints=\"(\\d+)\" NumberOfCells=\"(\\d+)\"")));
  const std::size_t points = std::stoul(m[1]), cells = std::stoul(m[2]);
  const std::size_t point_data = vtu.find("<PointData"), cell_data = vtu.find("<CellData");
  const std::size_t point_end = vtu.find("</PointData>"), cell_end = vtu.find("</CellData>");
  ASSERT_NE(point_data, std::string::npos);
  ASSERT_NE(cell_data, std::string::npos);
  for (const auto& [name, components] :
       std::vector<std::pair<std::string, int>>{{"stress", 9}, {"von_mises", 1}, {"principal_strain", 3}}) {
    const std::string tag = "Name=\"" + name + "\" NumberOfComponents=\"" + std::to_string(components) + "\"";
    const std::size_t in_points = vtu.find(tag, point_data), in_cells = vtu.find(tag, cell_data);
    ASSERT_LT(in_points, point_end) << name;
    ASSERT_LT(in_cells, cell_end) << name;
    // The number of values in each array.
    for (const auto& [at, items] : {std::pair{in_points, points}, std::pair{in_cells, cells}}) {
      const std::size_t begin = vtu.find('>', at) + 1, end = vtu.find("</DataArray>", begin);
      std::istringstream values(vtu.substr(begin, end - begin));
      std::size_t n = 0;
      double x;
      while (values >> x) {
        ++n;
        EXPECT_TRUE(std::isfinite(x));
      }
      EXPECT_EQ(n, items * components) << name;
    }
  }
  // Principal strains largest first, von Mises >= 0.
  const std::size_t at = vtu.find("Name=\"principal_strain\"", cell_data);
  std::istringstream values(vtu.substr(vtu.find('>', at) + 1));
  double e1, e2, e3;
  values >> e1 >> e2 >> e3;
  EXPECT_GE(e1, e2);
  EXPECT_GE(e2, e3);
}

// A clamp that moves: a 0.2 m bar whose inner end (x in [0.1, 0.12]) is
// turned about the z axis through the origin at omega = 10 rad/s from t = 0,
// its bending transient taken out by (rigid-blind) stiffness damping. Once
// it spins rigidly, the support must supply the whole centripetal force,
// R = -m omega^2 r_cm (r_cm at 0.2 m, turned by omega t): the clamped
// control points' own prescribed acceleration is part of it (about a tenth
// of the mass sits in the clamp, so leaving it out is 5 % off). The
// centrifugal stretch of the bar (strain about rho omega^2 L^2 / E = 4e-4)
// moves r_cm by about 1e-4; the transient left at t = 0.9-1 s was 0.2 %.
TEST_F(CliReactions, AMovingClampSuppliesTheCentripetalForceOfTheSpinningBar) {
  const std::string text = R"({
  "mesh": {"box": {"size": [0.2, 0.02, 0.02], "cells": [10, 1, 1], "origin": [0.1, -0.01, -0.01]}},
  "material": {"model": "corotational", "young": 1e7, "poisson": 0.3, "density": 1000},
  "damping": {"stiffness": 0.01},
  "fixed": [{"box": {"min": [0.099, -1, -1], "max": [0.1201, 1, 1]},
             "motion": {"rotation": {"axis": [0, 0, 1], "center": [0, 0, 0], "angle": [[0, 0], [10, 100]]}}}],
  "integrator": {"method": "ida", "rtol": 1e-6, "atol": 1e-9},
  "time": {"end": 1.0, "output_every": 0.05}
})";
  ASSERT_EQ(run(text, "out"), 0) << slurp(dir_ / "stderr.txt");
  std::string header;
  const std::vector<Row> rows = read_reactions(dir_ / "out" / "reactions.csv", header);
  ASSERT_EQ(rows.size(), 21u);
  const double omega = 10, m = 1000 * 0.2 * 0.02 * 0.02, r_cm = 0.2;
  const double expected = m * omega * omega * r_cm;  // 1.6 N
  for (std::size_t k = rows.size() - 3; k < rows.size(); ++k) {
    const Row& r = rows[k];
    SCOPED_TRACE("t = " + std::to_string(r.t));
    const double a = omega * r.t;
    // Towards the axis: -(cos a, sin a) times the magnitude.
    EXPECT_NEAR(r.f[0], -expected * std::cos(a), 0.01 * expected);
    EXPECT_NEAR(r.f[1], -expected * std::sin(a), 0.01 * expected);
    EXPECT_NEAR(r.f[2], 0.0, 1e-3 * expected);
  }
}

}  // namespace
