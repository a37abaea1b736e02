// The bbfem program on what a new user reaches for: a VegaFEM .veg mesh with
// its own materials (examples/scenes/veg_two_materials.json), `--set
// key=null` and `--set integrator.method=...` with the note it prints.
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct Result {
  int status = 0;
  std::string out, err;
};

using bbfem_test::slurp;

const std::string kScenes = BBFEM_SOURCE_DIR "/examples/scenes/";

class CliVeg : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = bbfem_test::scratch_dir("cli_veg"); }
  void TearDown() override { fs::remove_all(dir_); }

  Result bbfem(const std::string& args) {
    const std::string cmd = "cd '" + dir_.string() + "' && '" BBFEM_BIN_DIR "/bbfem' " + args +
                            " > stdout.txt 2> stderr.txt";
    Result r;
    r.status = std::system(cmd.c_str());
    r.out = slurp(dir_ / "stdout.txt");
    r.err = slurp(dir_ / "stderr.txt");
    return r;
  }

  // probes.csv of `out` as probe name -> displacement x.
  double ux(const std::string& out, const std::string& probe) {
    std::istringstream csv(slurp(dir_ / out / "probes.csv"));
    std::string line;
    std::getline(csv, line);
    EXPECT_EQ(line, "t,probe,ux,uy,uz");
    while (std::getline(csv, line)) {
      std::istringstream row(line);
      std::string t, name, value;
      std::getline(row, t, ',');
      std::getline(row, name, ',');
      std::getline(row, value, ',');
      if (name == probe) return std::stod(value);
    }
    ADD_FAILURE() << "no probe " << probe << " in " << out;
    return 0;
  }

  fs::path dir_;
};

// Two materials in series under an axial tip force F: with Poisson ratio 0
// the stress F/A is uniform and exact for any mesh whose material interface
// is a mesh plane, so u(x) is piecewise linear, u(L/2) = F (L/2) / (E1 A)
// and u(L) = u(L/2) + F (L/2) / (E2 A) (two springs in series).
TEST_F(CliVeg, TwoMaterialBarMatchesSpringsInSeries) {
  const Result r = bbfem("run '" + kScenes + "veg_two_materials.json' --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  const double F = 10, A = 0.1 * 0.1, half = 0.5, E1 = 2e7, E2 = 5e6;
  const double middle = F * half / (E1 * A), tip = middle + F * half / (E2 * A);
  EXPECT_NEAR(ux("out", "middle"), middle, 1e-9 * tip);
  EXPECT_NEAR(ux("out", "tip"), tip, 1e-9 * tip);
  EXPECT_EQ(r.err.find("note:"), std::string::npos) << r.err;

  // Without the file's materials the scene's (E = 1e6 by default) apply, and
  // the program says that the file's were left unused.
  const Result plain = bbfem("run '" + kScenes + "veg_two_materials.json' --out plain --set mesh.materials=null");
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_NE(plain.err.find("two_material_bar.veg: its 2 material regions are not applied (mesh.materials is "
                           "\"scene\"); set mesh.materials to \"file\" to use them"),
            std::string::npos)
      << plain.err;
  EXPECT_GT(ux("plain", "tip"), 5 * tip);  // a softer bar (and Poisson 0.3)

  // A scene region by the file's set name overrides the file's regions.
  const Result stiffer = bbfem("run '" + kScenes +
                               "veg_two_materials.json' --out stiffer "
                               "--set 'material.regions=[{\"elements\": \"soft\", \"young\": 2e7}]'");
  ASSERT_EQ(stiffer.status, 0) << stiffer.err;
  EXPECT_NEAR(ux("stiffer", "tip"), 2 * middle, 1e-9 * tip);
}

TEST_F(CliVeg, BadSetNameIsOneLineAndNoOutput) {
  const Result r = bbfem("run '" + kScenes +
                         "veg_two_materials.json' --out out --set 'material.regions[0].elements=hard'");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("veg_two_materials.json: material.regions[0].elements: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("has no element set 'hard' (its sets: allElements, soft)"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(CliVeg, MethodSwitchPrintsTheDroppedKeys) {
  std::ofstream(dir_ / "s.json") << R"({"mesh": {"box": {"size": [1, 0.1, 0.1], "cells": [2, 1, 1]}}, "degree": 1,
    "material": {"model": "linear"}, "fixed": [{"box": {"min": [-1e-9, -1, -1], "max": [1e-9, 1, 1]}}],
    "integrator": {"method": "implicit-euler", "dt": 0.01, "newton": "full"},
    "time": {"end": 0.02, "output_every": 0.01}})";
  const Result r = bbfem("run s.json --out out --set integrator.method=ida");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("note: --set integrator.method=ida drops integrator.dt, integrator.newton (not ida keys)\n"),
            std::string::npos)
      << r.err;
  EXPECT_NE(slurp(dir_ / "out" / "stats.json").find("\"method\": \"ida\""), std::string::npos);
  // In the file itself the same keys stay an error.
  std::ofstream(dir_ / "mixed.json") << R"({"mesh": {"box": {}}, "integrator": {"method": "ida", "dt": 0.01}})";
  const Result mixed = bbfem("run mixed.json --out out2");
  EXPECT_NE(mixed.status, 0);
  EXPECT_NE(mixed.err.find("mixed.json: integrator.dt: does not apply to method 'ida'"), std::string::npos) << mixed.err;
  // --set time=null: the defaults apply (end 1, output every 0.01); null no longer reads "got null null".
  const Result removed = bbfem("run s.json --out out3 --set time=null --set integrator.dt=0.5");
  ASSERT_EQ(removed.status, 0) << removed.err;
  const Result doubled = bbfem("run s.json --out out4 --set 'time={\"end\": null}'");
  EXPECT_NE(doubled.err.find("time.end: expected a number, got null\n"), std::string::npos) << doubled.err;
}

// The .veg's materials are part of the scene a checkpoint belongs to: after
// they change, --resume refuses the old checkpoints.
TEST_F(CliVeg, ResumeAfterTheFileMaterialsChangedIsRefused) {
  const std::string veg = slurp(kScenes + "two_material_bar.veg");
  std::ofstream(dir_ / "bar.veg") << veg;
  std::ofstream(dir_ / "s.json") << R"({"mesh": {"file": "bar.veg", "materials": "file"}, "degree": 1,
    "material": {"model": "linear"}, "fixed": [{"box": {"min": [-1e-9, -1, -1], "max": [1e-9, 1, 1]}}],
    "integrator": {"method": "implicit-euler", "dt": 0.01}, "time": {"end": 0.04, "output_every": 0.02}})";
  const Result first = bbfem("run s.json --out out --checkpoint-every 0.02");
  ASSERT_EQ(first.status, 0) << first.err;
  std::string changed = veg;
  changed.replace(changed.find("ENU, 500, 5e6, 0"), 16, "ENU, 500, 6e6, 0");
  std::ofstream(dir_ / "bar.veg") << changed;
  const Result resumed = bbfem("run s.json --out out --resume");
  EXPECT_NE(resumed.status, 0);
  EXPECT_NE(resumed.err.find("the checkpoint belongs to another scene"), std::string::npos) << resumed.err;
  // The same file again resumes.
  std::ofstream(dir_ / "bar.veg") << veg;
  const Result same = bbfem("run s.json --out out --resume");
  EXPECT_EQ(same.status, 0) << same.err;
}

}  // namespace
