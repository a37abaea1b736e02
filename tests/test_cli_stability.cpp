// `bbfem stability`: the stiff and extreme suite on a reduced set of cases
// (outcomes, inversion recovery, energy of undamped runs, the CSV's
// columns), and on temporary suites built to fail: a run that diverges must
// be a CLEAN-FAIL, a run killed at the timeout a BAD with exit status 1.
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using bbfem_test::slurp;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) {
      out.push_back(cell);
      cell.clear();
    } else cell += c;
  }
  out.push_back(cell);
  return out;
}

/// stability.csv as rows of column -> value.
struct Table {
  std::string header;
  std::vector<std::map<std::string, std::string>> rows;
};

Table read_table(const fs::path& p) {
  Table t;
  std::istringstream in(slurp(p));
  std::getline(in, t.header);
  const std::vector<std::string> names = split(t.header);
  std::string line;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    std::map<std::string, std::string> row;
    for (std::size_t k = 0; k < names.size() && k < cells.size(); ++k) row[names[k]] = cells[k];
    t.rows.push_back(row);
  }
  return t;
}

const char* kHeader =
    "case,method,variant,outcome,completed,steps,failures,step_cuts,newton_per_step,max_u,energy_drift,"
    "momentum_drift,nan,inverted_end,wall_s,message";

class Stability : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = bbfem_test::scratch_dir("cli_stability"); }
  void TearDown() override { fs::remove_all(dir_); }
  int bbfem(const std::string& args) {
    const std::string cmd = "cd '" + dir_.string() + "' && '" BBFEM_BIN_DIR "/bbfem' " + args +
                            " > stdout.txt 2> stderr.txt";
    const int status = std::system(cmd.c_str());
    err_ = slurp(dir_ / "stderr.txt");
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  fs::path dir_;
  std::string err_;
};

// A cube scene with the given initial scale, run to `end` (one output).
std::string cube_scene(const std::string& scale, double end) {
  return R"({"mesh": {"box": {"size": [1, 1, 1], "cells": [1, 1, 1]}}, "degree": 2,
  "material": {"model": "corotational", "young": 1e5, "poisson": 0.3, "density": 1000},
  "initial": {"scale": )" + scale + R"(},
  "integrator": {"method": "implicit-euler", "dt": 0.01},
  "time": {"end": )" + std::to_string(end) + R"(, "output_every": 0.01},
  "probes": [{"name": "c", "point": [1, 1, 1]}]})";
}

// The shipped suite, reduced: a damped inverted start must end with no
// inverted element, an undamped inverted (free, conservative) start must not
// gain energy beyond the documented 5 %, and nothing may be BAD.
TEST_F(Stability, ReducedShippedSuiteHasNoBadOutcome) {
  const int status = bbfem("stability --out out --cases inverted_damped,inverted_undamped --methods implicit-euler,ida");
  ASSERT_EQ(status, 0) << err_;
  const Table t = read_table(dir_ / "out/stability.csv");
  EXPECT_EQ(t.header, kHeader);
  ASSERT_EQ(t.rows.size(), 6u);  // implicit Euler linearized and full, IDA; two cases
  EXPECT_NE(slurp(dir_ / "out/stability.md").find("| case | method |"), std::string::npos);
  EXPECT_EQ(std::count(err_.begin(), err_.end(), '\n'), 6) << err_;  // a progress line per run
  for (const auto& row : t.rows) {
    SCOPED_TRACE(row.at("case") + " " + row.at("method") + " " + row.at("variant"));
    EXPECT_NE(row.at("outcome"), "BAD") << row.at("message");
    EXPECT_EQ(row.at("nan"), "false");
    if (row.at("case") == "inverted_damped") {
      EXPECT_EQ(row.at("outcome"), "PASS") << row.at("message");
      EXPECT_EQ(row.at("inverted_end"), "0");
    }
    if (row.at("case") != "inverted_undamped" || row.at("outcome") != "PASS") continue;
    // Energy growth of the undamped run from its own energy.csv, the bound of
    // the README: max_t (total - total(0)) <= 0.05 x max(kinetic + elastic).
    std::istringstream energy(
        slurp(dir_ / "out/runs/inverted_undamped" / (row.at("method") + "-" + row.at("variant")) / "energy.csv"));
    std::string line;
    std::getline(energy, line);
    ASSERT_EQ(line, "t,kinetic,elastic,gravity,external_work,dissipated,total");
    double total0 = NAN, growth = 0, scale = 0;
    int rows = 0;
    while (std::getline(energy, line)) {
      const std::vector<std::string> c = split(line);
      const double kinetic = std::stod(c[1]), elastic = std::stod(c[2]), total = std::stod(c[6]);
      if (rows++ == 0) total0 = total;
      growth = std::max(growth, total - total0);
      scale = std::max(scale, kinetic + elastic);
    }
    EXPECT_GT(rows, 10);
    EXPECT_GT(scale, 0);
    EXPECT_LE(growth, 0.05 * scale);
  }
}

// A start stretched 12-fold in x exceeds the divergence check's strain bound
// (10) at the first output time: every method must stop with an error line
// (CLEAN-FAIL), and a suite of CLEAN-FAILs exits 0.
TEST_F(Stability, DivergingRunIsACleanFail) {
  fs::create_directories(dir_ / "suite");
  std::ofstream(dir_ / "suite/overstretched.json") << cube_scene("[12, 1, 1]", 0.01);
  const int status = bbfem("stability --out out --suite suite --methods implicit-euler,generalized-alpha");
  EXPECT_EQ(status, 0) << err_;
  const Table t = read_table(dir_ / "out/stability.csv");
  ASSERT_EQ(t.rows.size(), 3u);
  for (const auto& row : t.rows) {
    EXPECT_EQ(row.at("outcome"), "CLEAN-FAIL") << row.at("method") << ": " << row.at("message");
    EXPECT_EQ(row.at("completed"), "false");
    EXPECT_FALSE(row.at("message").empty());
  }
}

// A timeout far below any run's time: the child is killed and reported as a
// hang (BAD), and the command exits 1.
TEST_F(Stability, TimeoutIsBadAndExitsNonZero) {
  fs::create_directories(dir_ / "suite");
  std::ofstream(dir_ / "suite/cube.json") << cube_scene("[1, 1, -0.5]", 1.0);
  const int status = bbfem("stability --out out --suite suite --methods arkode --timeout 0.001");
  EXPECT_EQ(status, 1) << err_;
  const Table t = read_table(dir_ / "out/stability.csv");
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(t.rows[0].at("outcome"), "BAD");
  EXPECT_NE(t.rows[0].at("message").find("hang"), std::string::npos) << t.rows[0].at("message");
}

// Bad options are one error line naming the option, before any run.
TEST_F(Stability, BadOptionsAreOneErrorLine) {
  EXPECT_EQ(bbfem("stability --out out --methods euler"), 1);
  EXPECT_NE(err_.find("--methods: unknown method 'euler'"), std::string::npos) << err_;
  EXPECT_EQ(std::count(err_.begin(), err_.end(), '\n'), 1) << err_;
  EXPECT_EQ(bbfem("stability --out out --cases no_such_case"), 1);
  EXPECT_NE(err_.find("--cases: no case 'no_such_case'"), std::string::npos) << err_;
  EXPECT_EQ(bbfem("stability --out out --timeout -1"), 1);
  EXPECT_NE(err_.find("--timeout"), std::string::npos) << err_;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// initial.twist against its closed form: a quarter turn per metre about
// the line through (0, 0.05, 0.05) along x takes the corner (1, 0.1, 0) of a
// 1 x 0.1 x 0.1 bar to (1, 0.1, 0.1), so u = (0, 0, 0.1) at t = 0, and the
// clamped end (x = 0) is not turned.
TEST_F(Stability, InitialTwistIsARotationGrowingAlongTheAxis) {
  std::ofstream(dir_ / "twist.json") << R"({"mesh": {"box": {"size": [1, 0.1, 0.1], "cells": [4, 1, 1]}},
  "material": {"model": "corotational", "young": 1e6, "poisson": 0.3, "density": 1000},
  "initial": {"twist": {"axis": [2, 0, 0], "point": [0, 0.05, 0.05], "angle_per_length": 1.5707963267948966}},
  "integrator": {"method": "implicit-euler", "dt": 0.01}, "time": {"end": 0.01, "output_every": 0.01},
  "probes": [{"name": "end", "point": [1, 0.1, 0]}, {"name": "root", "point": [0, 0.1, 0]}]})";
  ASSERT_EQ(bbfem("run twist.json --out out"), 0) << err_;
  std::istringstream probes(slurp(dir_ / "out/probes.csv"));
  std::string line;
  std::getline(probes, line);
  std::map<std::string, std::vector<double>> at0;
  while (std::getline(probes, line)) {
    const std::vector<std::string> c = split(line);
    if (std::stod(c[0]) == 0) at0[c[1]] = {std::stod(c[2]), std::stod(c[3]), std::stod(c[4])};
  }
  ASSERT_EQ(at0.size(), 2u);
  EXPECT_NEAR(at0["end"][0], 0, 1e-12);
  EXPECT_NEAR(at0["end"][1], 0, 1e-12);
  EXPECT_NEAR(at0["end"][2], 0.1, 1e-12);
  for (double x : at0["root"]) EXPECT_NEAR(x, 0, 1e-12);
  // A zero axis is an error naming the key.
  std::ofstream(dir_ / "bad.json") << R"({"mesh": {"box": {"size": [1, 0.1, 0.1], "cells": [4, 1, 1]}},
  "initial": {"twist": {"axis": [0, 0, 0], "angle_per_length": 1}},
  "integrator": {"method": "implicit-euler", "dt": 0.01}, "time": {"end": 0.01, "output_every": 0.01}})";
  EXPECT_EQ(bbfem("run bad.json --out out2"), 1);
  EXPECT_NE(err_.find("initial.twist.axis"), std::string::npos) << err_;
}

}  // namespace
