// The neo-Hookean material through the bbfem program: a static uniaxial
// stretch against its closed form, a swinging cantilever with every
// integrator, and the scene errors of the material.
#include "test_support.hpp"
#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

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

struct Result {
  int status = 0;
  std::string err;
};

class CliNeoHookean : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = bbfem_test::scratch_dir("cli_neo_hookean"); }
  void TearDown() override { fs::remove_all(dir_); }

  Result bbfem(const std::string& args) {
    const std::string cmd =
        "cd '" + dir_.string() + "' && '" BBFEM_BIN_DIR "/bbfem' " + args + " > stdout.txt 2> stderr.txt";
    Result r;
    r.status = std::system(cmd.c_str());
    r.err = bbfem_test::slurp(dir_ / "stderr.txt");
    return r;
  }
  void write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }
  /// Rows of a CSV file after its header, as numbers (non-numeric fields: NaN).
  std::vector<std::vector<double>> rows(const std::string& path) {
    std::istringstream in(bbfem_test::slurp(dir_ / path));
    std::string line;
    std::getline(in, line);
    std::vector<std::vector<double>> out;
    while (std::getline(in, line)) {
      std::vector<double> row;
      std::istringstream fields(line);
      std::string f;
      while (std::getline(fields, f, ',')) {
        char* end = nullptr;
        const double v = std::strtod(f.c_str(), &end);
        row.push_back(end != f.c_str() ? v : NAN);
      }
      out.push_back(row);
    }
    return out;
  }
  void expect_clean_failure(const Result& r, const std::string& what) {
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << "output folder left behind";
  }

  fs::path dir_;
};

// A 1 x 0.2 x 0.2 bar on rollers (x = 0: ux, y = 0: uy, z = 0: uz), the
// face x = 1 pulled by a dead load.
const char* kRollerBar = R"({
  "mesh":       {"box": {"size": [1.0, 0.2, 0.2], "cells": [3, 1, 1]}},
  "degree":     2,
  "material":   {"model": "neo-hookean", "young": 1e6, "poisson": 0.3, "density": 1000},
  "fixed":      [{"box": {"min": [-1e-9, -1, -1], "max": [1e-9, 2, 2]}, "components": "x"},
                 {"box": {"min": [-1, -1e-9, -1], "max": [2, 1e-9, 2]}, "components": "y"},
                 {"box": {"min": [-1, -1, -1e-9], "max": [2, 2, 1e-9]}, "components": "z"}],
  "loads":      [{"box": {"min": [0.999999, -1, -1], "max": [1.000001, 1, 1]}, "total_force": [FORCE, 0, 0]}],
  "integrator": {"method": "static", "tol": 1e-12},
  "probes":     [{"name": "corner", "point": [1.0, 0.2, 0.2]}]
})";

TEST_F(CliNeoHookean, StaticUniaxialStretchIsTheClosedForm) {
  // Bonet & Wood's W with F = diag(l1, l2, l2) and P22 = 0:
  // mu (l2^2 - 1) + lambda ln(l1 l2^2) = 0; P11 = mu (l1 - 1/l1) + lambda ln J / l1.
  const double E = 1e6, nu = 0.3, lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
  const double l1 = 1.8;
  double lo = 0.1, hi = 2;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (mu * (mid * mid - 1) + lambda * std::log(l1 * mid * mid) > 0 ? hi : lo) = mid;
  }
  const double l2 = 0.5 * (lo + hi), P11 = mu * (l1 - 1 / l1) + lambda * std::log(l1 * l2 * l2) / l1;
  std::string scene = kRollerBar;
  std::ostringstream force;
  force.precision(17);
  force << P11 * 0.04;
  scene.replace(scene.find("FORCE"), 5, force.str());
  write("bar.json", scene);
  const Result r = bbfem("run bar.json --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto p = rows("out/probes.csv");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NEAR(p[0][2], l1 - 1, 1e-9);
  EXPECT_NEAR(p[0][3], 0.2 * (l2 - 1), 1e-9);
  EXPECT_NEAR(p[0][4], 0.2 * (l2 - 1), 1e-9);
  const auto stats = nlohmann::json::parse(bbfem_test::slurp(dir_ / "out/stats.json"));
  EXPECT_EQ(stats["settings"]["material"], "neo-hookean");
  EXPECT_EQ(stats["completed"], true);
  EXPECT_FALSE(stats["settings"].contains("corotation"));
}

// A P2 cantilever (E = 1e5) falling under gravity from its rest shape.
const char* kSwing = R"({
  "mesh":       {"box": {"size": [0.4, 0.1, 0.1], "cells": [4, 1, 1]}},
  "degree":     2,
  "material":   {"model": "neo-hookean", "young": 1e5, "poisson": 0.3, "density": 1000},
  "gravity":    [0, 0, -9.81],
  "fixed":      [{"box": {"min": [-1e-9, -1, -1], "max": [1e-9, 1, 1]}}],
  "integrator": {"method": "ida", "rtol": 1e-6, "atol": 1e-9},
  "time":       {"end": 0.1, "output_every": 0.02},
  "probes":     [{"name": "tip", "point": [0.4, 0.05, 0.05]}]
})";

TEST_F(CliNeoHookean, EveryIntegratorRunsAFallingCantilever) {
  write("swing.json", kSwing);
  std::map<std::string, std::vector<double>> tip;  // method -> (ux, uy, uz) at t = 0.1
  const std::string fixed_step = " --set integrator.rtol=null --set integrator.atol=null --set integrator.dt=0.002";
  for (const std::string method : {"ida", "arkode", "implicit-euler", "generalized-alpha"}) {
    SCOPED_TRACE(method);
    const bool adaptive = method == "ida" || method == "arkode";
    const Result r = bbfem("run swing.json --out " + method + " --set integrator.method=" + method +
                           (adaptive ? std::string() : fixed_step));
    ASSERT_EQ(r.status, 0) << r.err;
    const auto stats = nlohmann::json::parse(bbfem_test::slurp(dir_ / method / "stats.json"));
    EXPECT_EQ(stats["completed"], true);
    EXPECT_EQ(stats["settings"]["material"], "neo-hookean");
    const auto p = rows(method + "/probes.csv");
    ASSERT_EQ(p.size(), 6u);
    EXPECT_NEAR(p.back()[0], 0.1, 1e-12);
    tip[method] = {p.back()[2], p.back()[3], p.back()[4]};
    EXPECT_LT(tip[method][2], -0.02);  // it fell
    const auto e = rows(method + "/energy.csv");
    ASSERT_EQ(e.size(), 6u);
    double scale = 0, drift = 0;
    for (const auto& row : e) {
      scale = std::max(scale, row[1] + row[2]);
      drift = std::max(drift, std::abs(row[6] - e[0][6]));
    }
    // The adaptive methods conserve the total to their tolerance; implicit
    // Euler dissipates (a few per cent here) and generalized-alpha (rho_inf
    // 0.9) a little.
    if (adaptive) EXPECT_LT(drift, 1e-4 * scale);
    else EXPECT_LT(drift, 0.2 * scale);
  }
  // IDA and ARKODE agree to their tolerance, the fixed-step schemes to their
  // step's accuracy.
  const double size = std::abs(tip["ida"][2]);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(tip["arkode"][c], tip["ida"][c], 1e-4 * size);
    EXPECT_NEAR(tip["generalized-alpha"][c], tip["ida"][c], 1e-2 * size);
    EXPECT_NEAR(tip["implicit-euler"][c], tip["ida"][c], 5e-2 * size);
  }
}

TEST_F(CliNeoHookean, SceneErrorsNameTheKey) {
  write("swing.json", kSwing);
  expect_clean_failure(bbfem("run swing.json --out out --set integrator.tangent=warped"), "integrator.tangent");
  expect_clean_failure(bbfem("run swing.json --out out --set material.quadrature_degree=6"),
                       "material.quadrature_degree");
  expect_clean_failure(bbfem("run swing.json --out out --set material.model=corotational --set material.quadrature_degree=5"),
                       "material.quadrature_degree");
  expect_clean_failure(bbfem("run swing.json --out out --set initial.scale=[1,1,-0.5]"), "initial.scale");
  expect_clean_failure(bbfem("run swing.json --out out --set material.model=neo-Hookean"), "material.model");
}

}  // namespace
