// `bbfem modes` end to end: the files (modes.csv with its exact header, one
// VTU per mode at the documented scale, modes.pvd, stats.json), the first
// frequency against beam theory, the zero modes of a free body, --set, the
// scene keys it does not use, and the errors of its options (one line,
// nothing written).
#include "test_support.hpp"

#include <bbfem/fem/beam_theory.hpp>
#include <bbfem/linalg/generalized_eigen.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using bbfem_test::scratch_dir;
using bbfem_test::slurp;

#define SKIP_WITHOUT_SPECTRA() \
  if (!bbfem::lanczos_available()) GTEST_SKIP() << "this build has no Spectra (libspectra-dev)"

struct Result {
  int status = 0;
  std::string out, err;
};

Result run_bbfem(const fs::path& dir, const std::string& args) {
  const std::string cmd =
      "cd '" + dir.string() + "' && '" BBFEM_BIN_DIR "/bbfem' " + args + " > stdout.txt 2> stderr.txt";
  Result r;
  r.status = std::system(cmd.c_str());
  r.out = slurp(dir / "stdout.txt");
  r.err = slurp(dir / "stderr.txt");
  return r;
}

// A P2 cantilever 1 x 0.1 x 0.05 (nu = 0), clamped at x = 0, with keys
// `bbfem modes` does not use (gravity, an integrator, time, probes).
const char* kCantilever = R"({
  "mesh": {"box": {"size": [1.0, 0.1, 0.05], "cells": [8, 2, 1]}}, "degree": 2,
  "material": {"model": "corotational", "young": 70e9, "poisson": 0.0, "density": 2700},
  "gravity": [0, 0, -9.81], "fixed": [{"box": {"min": [-1e-9, -1, -1], "max": [1e-9, 1, 1]}}],
  "integrator": {"method": "ida", "rtol": 1e-6}, "time": {"end": 0.1, "output_every": 0.01},
  "probes": [{"name": "tip", "point": [1.0, 0.05, 0.025]}]
})";

const char* kFreeBlock = R"({
  "mesh": {"box": {"size": [0.5, 0.3, 0.2], "cells": [2, 2, 1]}}, "degree": 2,
  "material": {"model": "linear", "young": 1e6, "poisson": 0.3, "density": 1000}
})";

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

std::vector<std::vector<std::string>> csv_rows(const std::string& text, std::string* header) {
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  *header = line;
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

/// The largest |displacement| among the points of a VTU file written by
/// bbfem (ASCII DataArray "displacement", 3 components).
double largest_displacement(const std::string& vtu) {
  const std::size_t at = vtu.find("Name=\"displacement\"");
  if (at == std::string::npos) return -1;
  const std::size_t begin = vtu.find('>', at) + 1, end = vtu.find("</DataArray>", begin);
  std::istringstream in(vtu.substr(begin, end - begin));
  double x, y, z, largest = 0;
  while (in >> x >> y >> z) largest = std::max(largest, std::sqrt(x * x + y * y + z * z));
  return largest;
}

TEST(CliModes, WritesFrequenciesShapesAndCollection) {
  SKIP_WITHOUT_SPECTRA();
  const fs::path dir = scratch_dir("cli_modes");
  write(dir / "beam.json", kCantilever);
  const Result r = run_bbfem(dir, "modes beam.json --count 4 --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("modes: "), std::string::npos) << r.err;  // progress on stderr
  EXPECT_NE(r.err.find("integrator, time"), std::string::npos) << r.err;  // says what it ignores
  EXPECT_NE(r.out.find("-> out"), std::string::npos) << r.out;

  std::string header;
  const auto rows = csv_rows(slurp(dir / "out" / "modes.csv"), &header);
  EXPECT_EQ(header, "mode,frequency_hz");
  ASSERT_EQ(rows.size(), 4u);
  double previous = 0;
  for (int i = 0; i < 4; ++i) {
    ASSERT_EQ(rows[i].size(), 2u);
    EXPECT_EQ(rows[i][0], std::to_string(i + 1));
    const double f = std::stod(rows[i][1]);
    EXPECT_GT(f, previous);
    previous = f;
  }
  // The first is the weak bending mode: Timoshenko's 41.06 Hz
  // (tests/test_modes.cpp checks finer meshes); 8 x 2 x 1 cells stay
  // within 0.5 % (measured +0.2 %).
  const bbfem::BeamSection beam = bbfem::rectangular_beam(1.0, 0.1, 0.05, 70e9, 0.0, 2700);
  EXPECT_NEAR(std::stod(rows[0][1]) / (bbfem::timoshenko_omega(beam, 1) / (2 * M_PI)), 1, 5e-3);

  const std::string pvd = slurp(dir / "out" / "modes.pvd");
  const double diagonal = std::sqrt(1.0 + 0.01 + 0.0025);
  for (int i = 1; i <= 4; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "mode_%03d.vtu", i);
    EXPECT_NE(pvd.find(std::string("file=\"") + name + "\""), std::string::npos) << name;
    EXPECT_NE(pvd.find("timestep=\"" + std::to_string(i) + "\""), std::string::npos) << i;
    // Scaled so that the largest nodal displacement is 0.1 of the
    // bounding box's diagonal (README).
    EXPECT_NEAR(largest_displacement(slurp(dir / "out" / name)), 0.1 * diagonal, 1e-9) << name;
  }
  const nlohmann::json stats = nlohmann::json::parse(slurp(dir / "out" / "stats.json"));
  EXPECT_EQ(stats["method"], "modes");
  EXPECT_EQ(stats["completed"], true);
  ASSERT_EQ(stats["modes"].size(), 4u);
  EXPECT_DOUBLE_EQ(stats["modes"][0]["frequency_hz"].get<double>(), std::stod(rows[0][1]));
  for (const auto& e : fs::directory_iterator(dir / "out"))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();

  // A second run with fewer modes leaves no mode file of the first.
  ASSERT_EQ(run_bbfem(dir, "modes beam.json --count 2 --out out").status, 0);
  EXPECT_TRUE(fs::exists(dir / "out" / "mode_002.vtu"));
  EXPECT_FALSE(fs::exists(dir / "out" / "mode_003.vtu"));
  EXPECT_EQ(csv_rows(slurp(dir / "out" / "modes.csv"), &header).size(), 2u);

  // --set: four times the modulus doubles every frequency.
  ASSERT_EQ(run_bbfem(dir, "modes beam.json --count 2 --out stiff --set material.young=280e9").status, 0);
  const auto stiff = csv_rows(slurp(dir / "stiff" / "modes.csv"), &header);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(std::stod(stiff[i][1]) / std::stod(rows[i][1]), 2, 1e-9) << i;
}

TEST(CliModes, FreeBodyHasSixZeroFrequencies) {
  SKIP_WITHOUT_SPECTRA();
  const fs::path dir = scratch_dir("cli_modes");
  write(dir / "block.json", kFreeBlock);
  const Result r = run_bbfem(dir, "modes block.json --count 7 --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  std::string header;
  const auto rows = csv_rows(slurp(dir / "out" / "modes.csv"), &header);
  ASSERT_EQ(rows.size(), 7u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(std::stod(rows[i][1]), 0.0) << i;
  EXPECT_GT(std::stod(rows[6][1]), 1.0);  // measured 17.9 Hz
  EXPECT_NE(r.err.find("6 zero modes"), std::string::npos) << r.err;
}

TEST(CliModes, BadOptionsAreOneLineErrorsAndWriteNothing) {
  SKIP_WITHOUT_SPECTRA();  // (without it every scene ends in the next test's error)
  const fs::path dir = scratch_dir("cli_modes");
  write(dir / "beam.json", kCantilever);
  write(dir / "bad.json", R"({"mesh": {"box": {"size": [1, 1, 1], "cells": [1, 1, 1]}},
                              "material": {"model": "linear", "young": -1}})");
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {" beam.json --count 0", "--count: expected a whole number >= 1, got '0'"},
      {" beam.json --count -3", "--count: expected a whole number >= 1, got '-3'"},
      {" beam.json --count 2.5", "--count: expected a whole number >= 1, got '2.5'"},
      {" beam.json --count abc", "--count: expected a whole number >= 1, got 'abc'"},
      {" beam.json --count", "--count needs a value"},
      {" beam.json --count 100000", "--count: expected at most"},
      {" beam.json --frequencies 3", "unknown option --frequencies"},
      {" beam.json beam.json", "more than one scene file"},
      {"", "no scene file given"},
      {" missing.json", "missing.json"},
      {" bad.json", "material.young"},
      {" beam.json --set material.poisson=0.7", "material.poisson"},
  };
  for (const Case& c : cases) {
    const Result r = run_bbfem(dir, "modes --out out" + c.args);
    EXPECT_NE(r.status, 0) << c.args;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << ": " << r.err;
    // Exactly one error line (the usage may follow a missing scene).
    std::size_t errors = 0;
    for (std::size_t at = r.err.find("error: "); at != std::string::npos; at = r.err.find("error: ", at + 1)) ++errors;
    EXPECT_EQ(errors, 1u) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / "out")) << c.args;
  }
}

TEST(CliModes, WithoutSpectraNamesThePackage) {
  if (bbfem::lanczos_available()) GTEST_SKIP() << "this build has Spectra";
  const fs::path dir = scratch_dir("cli_modes");
  write(dir / "beam.json", kCantilever);
  const Result r = run_bbfem(dir, "modes beam.json --out out");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("libspectra-dev"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace
