// Loads and motion in time through the bbfem program: the twisted bar of
// examples/scenes/twisted_bar.json (one end turned by 2 pi about the bar's
// axis, slowly, damped, then held) against Saint-Venant torsion; a block
// compressed by a moving plate against the static solve with the plate at
// its final place, in every integrator; the scene keys' errors; a run with a
// ramped load and a moving clamp stopped by SIGTERM and resumed, which must
// continue to the uninterrupted run's files byte for byte.
#include "cli_process.hpp"
#include "test_support.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;

namespace {

using bbfem_test::slurp;

const std::string kScenes = BBFEM_SOURCE_DIR "/examples/scenes/";

using bbfem_test::Result;
using bbfem_test::bbfem;  // SIGTERM after kill_after seconds of output

/// Rows of a CSV by column name (a probe name column as NaN).
std::vector<std::map<std::string, double>> read_csv(const fs::path& p) {
  std::istringstream in(slurp(p));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  {
    std::istringstream h(line);
    std::string f;
    while (std::getline(h, f, ',')) names.push_back(f);
  }
  std::vector<std::map<std::string, double>> rows;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string f;
    std::map<std::string, double> row;
    for (std::size_t k = 0; std::getline(fields, f, ',') && k < names.size(); ++k) {
      char* end = nullptr;
      const double x = std::strtod(f.c_str(), &end);
      row[names[k]] = end != f.c_str() ? x : std::nan("");
      if (names[k] == "probe") row["probe_x"] = std::strtod(f.c_str() + 1, nullptr);  // names "x0.50"
    }
    rows.push_back(row);
  }
  return rows;
}

// The twisted bar of examples/scenes/twisted_bar.json, 1 x 0.02 x 0.02 m,
// corotational P2, E = 1 MPa, nu = 0.3: the end x = 1 turned by a(t) from 0
// to 2 pi over 1 s about the bar's axis, mass damping, held to t = 1.4 s;
// here on 20 x 2 x 2 cells (the shipped 40 x 2 x 2 costs 7x more; its
// numbers are in the README). At rest the twist must be uniform, a probe on
// the side face at x turned by 2 pi x / L (mid-section: pi), and the elastic
// energy Saint-Venant's
//   E = G J (2 pi / L)^2 L / 2,  J = 0.1406 a^4 (square section, Timoshenko
// & Goodier, Theory of Elasticity, sec. 109: k1 = 0.141).
// Tolerances from this mesh, measured: a 0.01 rad twist of the linear
// material on it (one static solve, run here too) is 6.7% stiffer than
// Saint-Venant (the 2 x 2 section's warping resolution and the clamped ends'
// warping restraint; 2.1% on 40 x 4 x 4 cells); the full turn adds the
// corotational elements' own error, each element turning by 18 degrees along
// its length (+5.6% here, +~0% on 40 x 2 x 2 cells, where the full turn's
// energy is 1.045 x Saint-Venant against 1.053 for the linear twist), and
// the helical fibres' stretch between clamped ends (E/G (theta' r)^2 / 4 ~
// 0.3%). So: the energy above Saint-Venant and within 15%; the angles
// within 0.1 rad of the uniform twist (measured 0.067; 0.010 on 40 x 2 x 2).
TEST(CliMotion, TwistedBarMatchesSaintVenantTorsion) {
  const fs::path dir = bbfem_test::scratch_dir("cli_motion");
  const std::string cells = "mesh.box.cells=[20,2,2]";
  const Result r = bbfem(dir, {"run", kScenes + "twisted_bar.json", "--out", "out", "--set", cells});
  ASSERT_EQ(r.status, 0) << r.err;
  const double pi = std::acos(-1.0), a = 0.02, L = 1.0, G = 1e6 / (2 * 1.3);
  const double saint_venant = G * 0.1406 * std::pow(a, 4) * std::pow(2 * pi / L, 2) * L / 2;
  const auto energy = read_csv(dir / "out/energy.csv");
  ASSERT_FALSE(energy.empty());
  const double elastic = energy.back().at("elastic");
  std::printf("twisted bar: elastic energy %.6g J, Saint-Venant %.6g J, ratio %.4f\n", elastic, saint_venant,
              elastic / saint_venant);
  EXPECT_GT(elastic, saint_venant);
  EXPECT_LT(elastic, 1.15 * saint_venant);
  EXPECT_LT(energy.back().at("kinetic"), 1e-4 * elastic);  // at rest
  // Probes on the face y = a at mid-height: the angle of the offset from the axis.
  const double t_end = energy.back().at("t");
  double worst = 0, middle = 0;
  for (const auto& row : read_csv(dir / "out/probes.csv")) {
    if (row.at("t") != t_end) continue;
    const double x = row.at("probe_x");
    double angle = std::atan2(row.at("uz"), a / 2 + row.at("uy"));
    if (angle < -1e-6) angle += 2 * pi;
    worst = std::max(worst, std::abs(angle - 2 * pi * x / L));
    if (std::abs(x - 0.5) < 1e-9) middle = angle;
  }
  std::printf("twisted bar: mid-section angle %.4f (pi = %.4f), worst |angle - 2 pi x / L| = %.4f rad\n", middle, pi,
              worst);
  EXPECT_NEAR(middle, pi, 0.1);
  EXPECT_LT(worst, 0.1);

  // The same mesh's linear torsion stiffness, for the bound above.
  const Result lin = bbfem(dir, {"run", kScenes + "twisted_bar.json", "--out", "lin", "--set", cells, "--set",
                                 "material.model=linear",
                                 "--set", "integrator.method=static", "--set", "damping=null", "--set",
                                 "fixed[1].motion.rotation.angle=[[0,0],[1,0.01]]", "--set", "time.end=1"});
  ASSERT_EQ(lin.status, 0) << lin.err;
  const double small = read_csv(dir / "lin/energy.csv").back().at("elastic");
  const double ratio = small / (saint_venant * std::pow(0.01 / (2 * pi), 2));
  std::printf("twisted bar: linear 0.01 rad twist energy / Saint-Venant = %.4f\n", ratio);
  EXPECT_GT(ratio, 1.0);
  EXPECT_LT(ratio, 1.08);
  EXPECT_LT(elastic / saint_venant, ratio + 0.07);  // the full turn's own error, above
  fs::remove_all(dir);
}

/// A block 0.2 m on a side, P2 corotational, its bottom clamped and its top
/// face a plate pushed down 8 mm over 1 s and held (damped): one scene for
/// every method.
std::string plate_scene(const std::string& integrator) {
  return R"({
  "mesh": {"box": {"size": [0.2, 0.2, 0.2], "cells": [2, 2, 2]}},
  "material": {"model": "corotational", "young": 1e6, "poisson": 0.3, "density": 1000},
  "damping": {"mass": 60},
  "fixed": [{"box": {"min": [-1, -1, -1e-9], "max": [1, 1, 1e-9]}},
            {"box": {"min": [-1, -1, 0.199999], "max": [1, 1, 0.200001]},
             "motion": {"translation": [[0, 0, 0, 0], [1, 0, 0, -0.008]]}}],
  "integrator": )" + integrator + R"(,
  "time": {"end": 1.5, "output_every": 0.25},
  "probes": [{"name": "side", "point": [0.2, 0.1, 0.1]}, {"name": "corner", "point": [0.2, 0.2, 0.1]},
             {"name": "top", "point": [0.1, 0.1, 0.2]}]
})";
}

// The block's lowest mode (about 60 Hz) is far faster than the 1 s push, and
// the mass damping (alpha = 60, 8% of critical there) leaves exp(-15) of the
// ramp's transient by t = 1.5 s: the dynamic runs end at the static
// equilibrium with the plate 8 mm down, to within the methods' accuracy.
// The top probe moves with the plate exactly.
TEST(CliMotion, PlateCompressionEndsAtTheStaticSolution) {
  const fs::path dir = bbfem_test::scratch_dir("cli_motion");
  std::ofstream(dir / "static.json") << plate_scene(R"({"method": "static", "load_steps": 2})");
  const Result st = bbfem(dir, {"run", "static.json", "--out", "static", "--set", "damping=null"});
  ASSERT_EQ(st.status, 0) << st.err;
  std::map<std::string, std::array<double, 3>> reference;
  {
    std::istringstream in(slurp(dir / "static/probes.csv"));
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::istringstream f(line);
      std::string t, name, ux, uy, uz;
      std::getline(f, t, ',');
      std::getline(f, name, ',');
      std::getline(f, ux, ',');
      std::getline(f, uy, ',');
      std::getline(f, uz, ',');
      reference[name] = {std::stod(ux), std::stod(uy), std::stod(uz)};
    }
  }
  ASSERT_EQ(reference.size(), 3u);
  EXPECT_NEAR(reference["top"][2], -0.008, 1e-15);
  EXPECT_GT(reference["side"][0], 1e-4);  // the block bulges
  for (const std::string method : {R"({"method": "implicit-euler", "dt": 0.01, "newton": "full"})",
                                   R"({"method": "generalized-alpha", "dt": 0.01})",
                                   R"({"method": "ida", "rtol": 1e-6, "atol": 1e-9})",
                                   R"({"method": "arkode", "rtol": 1e-6, "atol": 1e-9})"}) {
    SCOPED_TRACE(method);
    std::ofstream(dir / "dynamic.json") << plate_scene(method);
    fs::remove_all(dir / "dynamic");
    const Result r = bbfem(dir, {"run", "dynamic.json", "--out", "dynamic"});
    ASSERT_EQ(r.status, 0) << r.err;
    std::istringstream in(slurp(dir / "dynamic/probes.csv"));
    std::string line;
    std::getline(in, line);
    std::map<std::string, std::array<double, 3>> last;
    while (std::getline(in, line)) {
      std::istringstream f(line);
      std::string t, name, ux, uy, uz;
      std::getline(f, t, ',');
      std::getline(f, name, ',');
      std::getline(f, ux, ',');
      std::getline(f, uy, ',');
      std::getline(f, uz, ',');
      last[name] = {std::stod(ux), std::stod(uy), std::stod(uz)};
    }
    EXPECT_NEAR(last["top"][2], -0.008, 1e-12);
    for (const auto& [name, u] : reference)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(last[name][c], u[c], 2e-3 * 0.008) << name << " " << c;
    std::printf("plate, %s: side ux %.6e (static %.6e)\n", method.c_str(), last["side"][0], reference["side"][0]);
  }
  fs::remove_all(dir);
}

// Bad time functions and motions: one line naming the key, no output folder.
TEST(CliMotion, BadTimeFunctionsAndMotionsNameTheKey) {
  const fs::path dir = bbfem_test::scratch_dir("cli_motion");
  const std::string base = plate_scene(R"({"method": "implicit-euler", "dt": 0.01})");
  std::ofstream(dir / "scene.json") << base;
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"loads=[{\"box\":{\"min\":[-1,-1,-1],\"max\":[1,1,1]},\"total_force\":[0,0,1],\"scale\":[[0,0],[1,1],[1,2]]}]"},
       "loads[0].scale[2]: the times must increase strictly"},
      {{"gravity_scale=[[0,1],[0.5]]"}, "gravity_scale[1]: expected a point [t, s]"},
      {{"gravity_scale=[[0,\"a\"]]"}, "gravity_scale[0][1]: expected a number"},
      {{"fixed[0].components=\"xy\"", "fixed[0].motion={\"translation\":[[0,0,0,0]]}"},
       "fixed[0].motion: a prescribed motion needs all three components"},
      {{"fixed[1].motion.rotation={\"axis\":[0,0,0],\"angle\":[[0,0]]}"}, "fixed[1].motion.rotation.axis: must not be"},
      {{"fixed[1].motion.rotation={\"axis\":[0,0,1]}"}, "fixed[1].motion.rotation.angle: is required"},
      {{"fixed[1].motion.spin=1"}, "fixed[1].motion.spin: unknown key"},
      {{"fixed[1].motion.translation=[[0,0,0,0],[-1,0,0,0]]"}, "fixed[1].motion.translation[1]: the times must increase"},
  };
  for (const auto& [sets, expected] : cases) {
    SCOPED_TRACE(sets.front());
    std::vector<std::string> args = {"run", "scene.json", "--out", "out"};
    for (const std::string& set : sets) {
      args.push_back("--set");
      args.push_back(set);
    }
    const Result r = bbfem(dir, args);
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out"));
  }
  fs::remove_all(dir);
}

// A ramped, released load and a moving clamp, implicit Euler: stopped by
// SIGTERM and resumed, the run must end with the uninterrupted run's files
// byte for byte (the loads' time functions, the motion and the work of the
// varying load continue from the checkpoint).
TEST(CliMotion, ResumedRunWithTimeFunctionsContinuesBitwise) {
  const fs::path dir = bbfem_test::scratch_dir("cli_motion");
  std::ofstream(dir / "scene.json") << R"({
  "mesh": {"box": {"size": [1.0, 0.1, 0.1], "cells": [6, 1, 1]}},
  "material": {"model": "corotational", "young": 1e5, "poisson": 0.3, "density": 1000},
  "gravity": [0, 0, -9.81], "gravity_scale": [[0, 0], [0.2, 1]],
  "fixed": [{"box": {"min": [-1e-9, -1, -1], "max": [1e-9, 1, 1]},
             "motion": {"rotation": {"axis": [0, 1, 0], "center": [0, 0.05, 0.05], "angle": [[0.1, 0], [0.4, 0.3]]}}}],
  "loads": [{"box": {"min": [0.999, -1, -1], "max": [1.001, 1, 1]}, "total_force": [0, 0, 1],
             "scale": [[0.05, 0], [0.15, 1], [0.25, 0]]}],
  "integrator": {"method": "implicit-euler", "dt": 0.002},
  "time": {"end": 0.5, "output_every": 0.01},
  "probes": [{"name": "tip", "point": [1.0, 0.05, 0.05]}]
})";
  const Result ref = bbfem(dir, {"run", "scene.json", "--out", "ref"});
  ASSERT_EQ(ref.status, 0) << ref.err;
  const Result cut = bbfem(dir, {"run", "scene.json", "--out", "cut", "--checkpoint-every", "0.05"}, 0.5 * ref.seconds);
  std::printf("resume: uninterrupted %.2f s, SIGTERM after %.2f s: status %d\n", ref.seconds, 0.5 * ref.seconds,
              cut.status);
  ASSERT_TRUE(cut.status == 3 || cut.status == 0) << cut.err;
  if (cut.status == 3) {
    const Result resumed = bbfem(dir, {"run", "scene.json", "--resume", "cut"});
    ASSERT_EQ(resumed.status, 0) << resumed.err;
  }
  bool same = true;
  for (const std::string f : {"probes.csv", "energy.csv", "momentum.csv", "solver.csv"}) {
    EXPECT_EQ(slurp(dir / "cut" / f), slurp(dir / "ref" / f)) << f;
    same = same && slurp(dir / "cut" / f) == slurp(dir / "ref" / f);
  }
  if (same) fs::remove_all(dir);  // else kept to be looked at
}

// An undamped cantilever under gravity ramped in over 0.2 s and a tip force
// pulse (up 0.05-0.15 s, down to 0.25 s), IDA at a tight tolerance:
// energy.csv's total (external_work with the time functions' part,
// load_work.hpp) must stay constant to the trapezoid rule's accuracy on
// output steps of 5 ms (the run would also be stopped as diverged if its
// energy grew).
TEST(CliMotion, RampedLoadsKeepTheEnergyBalance) {
  const fs::path dir = bbfem_test::scratch_dir("cli_motion");
  std::ofstream(dir / "scene.json") << R"({
  "mesh": {"box": {"size": [1.0, 0.1, 0.1], "cells": [6, 1, 1]}},
  "material": {"model": "corotational", "young": 1e5, "poisson": 0.3, "density": 1000},
  "gravity": [0, 0, -9.81], "gravity_scale": [[0, 0], [0.2, 1]],
  "fixed": [{"box": {"min": [-1e-9, -1, -1], "max": [1e-9, 1, 1]}}],
  "loads": [{"box": {"min": [0.999, -1, -1], "max": [1.001, 1, 1]}, "total_force": [0, 0, 5],
             "scale": [[0.05, 0], [0.15, 1], [0.25, 0]]}],
  "integrator": {"method": "ida", "rtol": 1e-8, "atol": 1e-11},
  "time": {"end": 0.5, "output_every": 0.005},
  "probes": [{"name": "tip", "point": [1.0, 0.05, 0.05]}]
})";
  const Result r = bbfem(dir, {"run", "scene.json", "--out", "out"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto energy = read_csv(dir / "out/energy.csv");
  double drift = 0, scale = 0;
  for (const auto& row : energy) {
    drift = std::max(drift, std::abs(row.at("total") - energy.front().at("total")));
    scale = std::max(scale, row.at("kinetic") + row.at("elastic") + std::abs(row.at("gravity")) +
                                std::abs(row.at("external_work")));
  }
  std::printf("ramped loads: energy drift %.3e J of %.3e J (%.2e)\n", drift, scale, drift / scale);
  EXPECT_GT(scale, 0);
  EXPECT_LT(drift, 1e-6 * scale);
  fs::remove_all(dir);
}

}  // namespace
