// Scene-level tests: the bbfem program run on scene files, its output folder
// and its errors.
#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

struct Result {
  int status = 0;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (std::string("bbfem_cli_") + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Runs `bbfem ARGS` in the test folder.
  Result bbfem(const std::string& args) {
    const std::string cmd = "cd '" + dir_.string() + "' && '" BBFEM_BIN_DIR "/bbfem' " + args +
                            " > stdout.txt 2> stderr.txt";
    Result r;
    r.status = std::system(cmd.c_str());
    r.out = slurp(dir_ / "stdout.txt");
    r.err = slurp(dir_ / "stderr.txt");
    return r;
  }
  fs::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return dir_ / name;
  }
  /// The program failed with one line on stderr containing `what`, and left
  /// no output folder.
  void expect_clean_failure(const Result& r, const std::string& what) {
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << "output folder left behind";
  }

  fs::path dir_;
};

const std::string kScenes = BBFEM_SOURCE_DIR "/examples/scenes/";

TEST_F(Cli, TipLoadSceneReproducesTimoshenko) {
  const Result r = bbfem("run '" + kScenes + "cantilever_tip_load.json' --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream csv(slurp(dir_ / "out/probes.csv"));
  std::string header, row;
  std::getline(csv, header);
  EXPECT_EQ(header, "t,probe,ux,uy,uz");
  ASSERT_TRUE(std::getline(csv, row));
  std::replace(row.begin(), row.end(), ',', ' ');
  std::istringstream fields(row);
  double t, ux, uy, uz;
  std::string name;
  fields >> t >> name >> ux >> uy >> uz;
  EXPECT_EQ(name, "tip");
  const double E = 1e7, G = E / 2.6, I = 1e-4 / 12, A = 0.01;
  const double ref = 10.0 / (3 * E * I) + 10.0 / (5.0 / 6 * G * A);
  EXPECT_LT(std::abs(-uz - ref) / ref, 0.02) << uz << " vs " << -ref;

  const auto stats = nlohmann::json::parse(slurp(dir_ / "out/stats.json"));
  EXPECT_EQ(stats["method"], "static");
  EXPECT_EQ(stats["mesh"]["tets"], 20 * 2 * 2 * 6);
  EXPECT_GT(stats["mesh"]["dofs"].get<int>(), 0);
  EXPECT_LT(stats["residual_norm"].get<double>(), 1e-8);
  for (const char* k : {"setup", "assembly", "rotations", "factorization", "solve", "output", "total"})
    EXPECT_TRUE(stats["seconds"].contains(k)) << k;
  for (const char* k : {"steps", "residual_evaluations", "newton_iterations", "rotation_updates", "svd_fallbacks"})
    EXPECT_TRUE(stats["counters"].contains(k)) << k;
  EXPECT_TRUE(fs::exists(dir_ / "out/energy.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "out/series.pvd"));  // not asked for
}

TEST_F(Cli, DemoWritesFramesAndCollection) {
  const Result r = bbfem("run '" + kScenes + "cantilever.json' --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "out/frames/frame_00000.vtu"));
  const std::string pvd = slurp(dir_ / "out/series.pvd");
  EXPECT_NE(pvd.find("frames/frame_00000.vtu"), std::string::npos);
  const std::string vtu = slurp(dir_ / "out/frames/frame_00000.vtu");
  EXPECT_NE(vtu.find("det_F"), std::string::npos);
  for (const auto& entry : fs::recursive_directory_iterator(dir_ / "out"))
    EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
}

/// Rows of a CSV file (header dropped), split at commas.
std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

TEST_F(Cli, InvertedCubeRecoversWithFramesAndCsvs) {
  const Result r = bbfem("run '" + kScenes + "inverted_cube.json' --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  // 4 s at every 0.05 s: 81 output times including t = 0.
  const auto energy = csv_rows(slurp(dir_ / "out/energy.csv"));
  ASSERT_EQ(energy.size(), 81u);
  EXPECT_EQ(slurp(dir_ / "out/energy.csv").substr(0, 32), "t,kinetic,elastic,gravity,total\n");
  EXPECT_GT(std::stod(energy.front()[2]), 1.0);              // squashed: elastic energy stored
  EXPECT_LT(std::stod(energy.back()[4]), 1e-6 * std::stod(energy.front()[4]));  // settled
  const auto probes = csv_rows(slurp(dir_ / "out/probes.csv"));
  ASSERT_EQ(probes.size(), 2 * 81u);
  // top - bottom: -0.5 at the start (inverted), back to +1 at the end.
  EXPECT_NEAR(std::stod(probes[0][4]) - std::stod(probes[1][4]) + 1.0, -0.5, 1e-12);
  const auto& top = probes[probes.size() - 2];
  const auto& bottom = probes.back();
  EXPECT_NEAR(1.0 + std::stod(top[4]) - std::stod(bottom[4]), 1.0, 1e-3);
  const auto solver = csv_rows(slurp(dir_ / "out/solver.csv"));
  ASSERT_EQ(solver.size(), 81u);
  EXPECT_EQ(solver.front()[5], "48");  // every element inverted at t = 0 (2 x 2 x 2 cells of 6 tets)
  EXPECT_EQ(solver.back()[5], "0");
  EXPECT_EQ(solver.back()[4], "0");   // no SVD fallback at the end
  const auto stats = nlohmann::json::parse(slurp(dir_ / "out/stats.json"));
  EXPECT_EQ(stats["method"], "implicit-euler");
  EXPECT_EQ(stats["counters"]["steps"], 400);
  EXPECT_GT(stats["counters"]["svd_fallbacks"].get<long>(), 0);
  EXPECT_GE(stats["counters"]["rotation_updates"].get<long>(), stats["counters"]["residual_evaluations"].get<long>());
  EXPECT_TRUE(fs::exists(dir_ / "out/frames/frame_00080.vtu"));
  EXPECT_FALSE(fs::exists(dir_ / "out/frames/frame_00081.vtu"));
  const std::string pvd = slurp(dir_ / "out/series.pvd");
  EXPECT_NE(pvd.find("frames/frame_00080.vtu"), std::string::npos);
}

TEST_F(Cli, NewtonFailureEndsWithTheCountersAndKeepsTheOutput) {
  // Full Newton from an inverted start with a large step and 2 iterations.
  const Result r = bbfem("run '" + kScenes + "inverted_cube.json' --out out --set integrator.newton=full "
                         "--set integrator.max_newton_iterations=2 --set integrator.tol=1e-12 --set output.vtu=false");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("did not converge"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("convergence failures"), std::string::npos) << r.err;
  const auto stats = nlohmann::json::parse(slurp(dir_ / "out/stats.json"));
  EXPECT_EQ(stats["completed"], false);
  EXPECT_EQ(stats["counters"]["convergence_failures"], 1);
}

TEST_F(Cli, SetOverridesAKey) {
  const Result r = bbfem("run '" + kScenes + "cantilever_tip_load.json' --out out --set degree=1");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto stats = nlohmann::json::parse(slurp(dir_ / "out/stats.json"));
  EXPECT_EQ(stats["mesh"]["control_points"], stats["mesh"]["vertices"]);
}

TEST_F(Cli, MissingSceneFile) {
  expect_clean_failure(bbfem("run nothere.json --out out"), "nothere.json");
}

TEST_F(Cli, BadKeyIsNamed) {
  expect_clean_failure(bbfem("run '" + kScenes + "cantilever.json' --out out --set material.young=-3"),
                       "material.young");
}

TEST_F(Cli, UnknownKeyIsNamed) {
  expect_clean_failure(bbfem("run '" + kScenes + "cantilever.json' --out out --set colour=1"), "colour");
}

TEST_F(Cli, ProbeOutsideTheMeshIsNamed) {
  expect_clean_failure(
      bbfem("run '" + kScenes + "cantilever.json' --out out --set 'probes[1].point=[3,0,0]'"),
      "probes[1]");
}

TEST_F(Cli, BadMeshFileIsNamedWithItsLine) {
  write("bad.mesh", "MeshVersionFormatted 2\nDimension 3\nVertices\n2\n0 0 0 0\n1 nan 0 0\nEnd\n");
  write("scene.json", R"({"mesh": {"file": "bad.mesh"}, "material": {"model": "linear"}})");
  expect_clean_failure(bbfem("run scene.json --out out"), "bad.mesh:6");
}

TEST_F(Cli, InvertedTetInMeshFileIsNamed) {
  write("inv.mesh",
        "MeshVersionFormatted 2\nDimension 3\nVertices\n4\n0 0 0 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\n"
        "Tetrahedra\n1\n1 3 2 4 0\nEnd\n");
  write("scene.json", R"({"mesh": {"file": "inv.mesh"}, "material": {"model": "linear"}})");
  expect_clean_failure(bbfem("run scene.json --out out"), "inverted");
}

TEST_F(Cli, InfoCountsInvertedTetsThatRunRefuses) {
  write("inv.mesh",
        "MeshVersionFormatted 2\nDimension 3\nVertices\n5\n0 0 0 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\n1 1 1 0\n"
        "Tetrahedra\n2\n1 2 3 4 0\n1 3 2 5 0\nEnd\n");
  const Result r = bbfem("info inv.mesh");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("tets: 2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("inverted tets: 1"), std::string::npos) << r.out;
  EXPECT_NE(bbfem("info missing.mesh").status, 0);
}

TEST_F(Cli, UnsupportedFeatureIsAClearError) {
  expect_clean_failure(
      bbfem("run '" + kScenes + "cantilever.json' --out out --set material.model=corotational"),
      "material.model: a static solve with 'corotational' is not supported yet");
}

TEST_F(Cli, UsageErrors) {
  const Result r = bbfem("frobnicate");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("frobnicate"), std::string::npos);
  EXPECT_NE(bbfem("run").status, 0);
  EXPECT_NE(bbfem("run a.json --out").status, 0);
}

}  // namespace
