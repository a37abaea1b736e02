// Scene-level tests: the bbfem program run on scene files, its output folder
// and its errors.
#include "test_support.hpp"
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/util/parallel.hpp>
#include <nlohmann/json.hpp>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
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

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = bbfem_test::scratch_dir("cli");  // fresh, named with the process id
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

TEST_F(Cli, StatsReportTheThreadCountFromOmpNumThreads) {
  // The child process inherits OMP_NUM_THREADS from this one.
  const char* saved = std::getenv("OMP_NUM_THREADS");
  const std::string restore = saved ? saved : "";
  for (int threads : {1, 2}) {
    setenv("OMP_NUM_THREADS", std::to_string(threads).c_str(), 1);
    const std::string out = "out" + std::to_string(threads);
    const Result r = bbfem("run '" + kScenes + "cantilever_tip_load.json' --out " + out);
    ASSERT_EQ(r.status, 0) << r.err;
    const auto stats = nlohmann::json::parse(slurp(dir_ / out / "stats.json"));
    EXPECT_EQ(stats["threads"], bbfem::openmp_enabled() ? threads : 1);
  }
  if (saved) setenv("OMP_NUM_THREADS", restore.c_str(), 1);
  else unsetenv("OMP_NUM_THREADS");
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

/// Two runs' probes.csv side by side: the largest displacement component of
/// the first and the largest difference between the two, over every row.
struct ProbeComparison {
  std::size_t rows = 0;  // of the first; 0 when the files have different row counts
  double scale = 0, diff = 0;
};

ProbeComparison compare_probes(const fs::path& a_csv, const fs::path& b_csv) {
  const auto a = csv_rows(slurp(a_csv)), b = csv_rows(slurp(b_csv));
  ProbeComparison c;
  if (a.size() != b.size()) return c;
  c.rows = a.size();
  for (std::size_t row = 0; row < a.size(); ++row)
    for (std::size_t col = 2; col < 5; ++col) {
      c.scale = std::max(c.scale, std::abs(std::stod(a[row][col])));
      c.diff = std::max(c.diff, std::abs(std::stod(a[row][col]) - std::stod(b[row][col])));
    }
  return c;
}

TEST_F(Cli, InvertedCubeRecoversWithFramesAndCsvs) {
  const Result r = bbfem("run '" + kScenes + "inverted_cube.json' --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  // 4 s at every 0.05 s: 81 output times including t = 0.
  const auto energy = csv_rows(slurp(dir_ / "out/energy.csv"));
  ASSERT_EQ(energy.size(), 81u);
  EXPECT_EQ(slurp(dir_ / "out/energy.csv").substr(0, 57), "t,kinetic,elastic,gravity,external_work,dissipated,total\n");
  EXPECT_GT(std::stod(energy.front()[2]), 1.0);              // squashed: elastic energy stored
  const double stored = std::stod(energy.front()[6]);
  EXPECT_LT(std::stod(energy.back()[1]) + std::stod(energy.back()[2]), 1e-6 * stored);  // settled
  // The damping took 18.5 % of it (measured; full Newton on the same steps,
  // the backward-Euler solution itself, books 19.3 %, while the linearized
  // step with the indefinite exact Hessian of the inverted elements booked
  // 42 %), backward Euler's own numerical dissipation at dt = 0.01 the rest,
  // so total only decreases.
  EXPECT_GT(std::stod(energy.back()[5]), 0.15 * stored);
  EXPECT_LT(std::stod(energy.back()[5]), 0.25 * stored);
  EXPECT_LE(std::stod(energy.back()[6]), stored);
  const auto probes = csv_rows(slurp(dir_ / "out/probes.csv"));
  ASSERT_EQ(probes.size(), 2 * 81u);
  // top - bottom: -0.5 at the start (inverted), back to +1 at the end.
  EXPECT_NEAR(std::stod(probes[0][4]) - std::stod(probes[1][4]) + 1.0, -0.5, 1e-12);
  const auto& top = probes[probes.size() - 2];
  const auto& bottom = probes.back();
  // Back in shape (the distance from bottom to top is 1 again); the free
  // cube may settle turned, as its internal forces carry no net torque but
  // deformation can still reorient it (measured: tilted by 11 degrees).
  const double dx = std::stod(top[2]) - std::stod(bottom[2]), dy = std::stod(top[3]) - std::stod(bottom[3]),
               dz = 1.0 + std::stod(top[4]) - std::stod(bottom[4]);
  EXPECT_NEAR(std::sqrt(dx * dx + dy * dy + dz * dz), 1.0, 1e-6);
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
  // Full Newton from the inverted start, with neither step cutting nor the
  // fallback: the first step fails once and the run ends there.
  const Result r = bbfem("run '" + kScenes + "inverted_cube.json' --out out --set integrator.newton=full "
                         "--set integrator.max_step_cuts=0 --set integrator.fallback_step=false --set output.vtu=false");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("failed at the step floor h = 0.01 (dt / 2^0, max_step_cuts 0): Newton did not converge"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("1 convergence failures"), std::string::npos) << r.err;
  const auto stats = nlohmann::json::parse(slurp(dir_ / "out/stats.json"));
  EXPECT_EQ(stats["completed"], false);
  EXPECT_EQ(stats["counters"]["convergence_failures"], 1);
  EXPECT_EQ(stats["counters"]["step_cuts"], 0);
  EXPECT_EQ(stats["counters"]["steps"], 0);
  EXPECT_EQ(stats["settings"]["max_step_cuts"], 0);
  EXPECT_EQ(csv_rows(slurp(dir_ / "out/probes.csv")).size(), 2u);  // t = 0 kept
}

TEST_F(Cli, StepCuttingRescuesTheRunAndOutputTimesStayNominal) {
  // The same start with the default cutting (fallback off): the first step
  // is retried as two halves, which converge, and the run completes.
  const Result r = bbfem("run '" + kScenes + "inverted_cube.json' --out out --set integrator.newton=full "
                         "--set integrator.fallback_step=false --set time.end=0.5 --set output.vtu=false");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto stats = nlohmann::json::parse(slurp(dir_ / "out/stats.json"));
  EXPECT_EQ(stats["completed"], true);
  EXPECT_GE(stats["counters"]["step_cuts"].get<long>(), 1);
  EXPECT_EQ(stats["counters"]["fallback_steps"], 0);
  EXPECT_EQ(stats["counters"]["convergence_failures"], stats["counters"]["step_cuts"]);
  EXPECT_EQ(stats["counters"]["steps"].get<long>(), 50 + stats["counters"]["step_cuts"].get<long>());
  const auto probes = csv_rows(slurp(dir_ / "out/probes.csv"));
  ASSERT_EQ(probes.size(), 2 * 11u);
  for (std::size_t k = 0; k < probes.size(); ++k) EXPECT_NEAR(std::stod(probes[k][0]), 0.05 * (k / 2), 1e-12);
  const auto solver = csv_rows(slurp(dir_ / "out/solver.csv"));
  EXPECT_EQ(std::stod(solver.back()[3]), 0.01);  // back to the nominal step
}

// ---- Energy and momentum accounting, divergence ----

/// A CSV file as numbers, by column name (the header must be `header`).
class Table {
 public:
  Table(const std::string& text, const std::string& header) {
    std::istringstream in(text);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, header);
    std::stringstream hs(line);
    for (std::string name; std::getline(hs, name, ',');) names_.push_back(name);
    while (std::getline(in, line)) {
      std::vector<double> row;
      std::stringstream ls(line);
      for (std::string cell; std::getline(ls, cell, ',');) row.push_back(std::stod(cell));
      EXPECT_EQ(row.size(), names_.size()) << line;
      rows_.push_back(row);
    }
  }
  std::size_t size() const { return rows_.size(); }
  double operator()(std::size_t row, const std::string& name) const {
    const auto c = std::find(names_.begin(), names_.end(), name);
    if (c == names_.end()) throw std::invalid_argument("no column " + name);
    return rows_.at(row).at(static_cast<std::size_t>(c - names_.begin()));
  }
  double max(const std::string& name) const {
    double m = -INFINITY;
    for (std::size_t r = 0; r < size(); ++r) m = std::max(m, (*this)(r, name));
    return m;
  }
  /// max_r |x_r - x_0| of a column.
  double drift(const std::string& name) const {
    double d = 0;
    for (std::size_t r = 0; r < size(); ++r) d = std::max(d, std::abs((*this)(r, name) - (*this)(0, name)));
    return d;
  }

 private:
  std::vector<std::string> names_;
  std::vector<std::vector<double>> rows_;
};

const char* kEnergyHeader = "t,kinetic,elastic,gravity,external_work,dissipated,total";
const char* kMomentumHeader = "t,px,py,pz,lx,ly,lz";

/// A free corotational bar, 1 x 0.2 x 0.2 m (mass 40 kg, centroid
/// (0.5, 0.1, 0.1)), 4 x 1 x 1 cells of degree 2, with the given initial
/// state and integrator.
std::string free_bar(const std::string& initial, const std::string& integrator, const std::string& extra = "") {
  return R"({"mesh": {"box": {"size": [1, 0.2, 0.2], "cells": [4, 1, 1]}}, "degree": 2,
             "material": {"model": "corotational", "young": 1e5, "poisson": 0.3, "density": 1000},
             "initial": )" + initial + R"(, "integrator": )" + integrator + extra +
         R"(, "time": {"end": 0.5, "output_every": 0.05}})";
}

const std::string kSpin = R"({"velocity": {"angular": [0, 1, 3]}})";

TEST_F(Cli, SpinningFreeBodyConservesEnergyAndAngularMomentum) {
  // Undamped, consistent corotation: kinetic and elastic energy trade (the
  // bar stretches as it spins) and their sum stays put to the tolerance.
  write("scene.json", free_bar(kSpin, R"({"method": "arkode", "rtol": 1e-8, "atol": 1e-10})"));
  const Result r = bbfem("run scene.json --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  const Table e(slurp(dir_ / "out/energy.csv"), kEnergyHeader);
  ASSERT_EQ(e.size(), 11u);
  EXPECT_GT(e.max("elastic"), 0.1);  // it does stretch (measured 0.62 J)
  EXPECT_EQ(e.max("dissipated"), 0);
  EXPECT_EQ(e.max("external_work"), 0);
  // Measured: 1e-11 of the largest kinetic energy (17.3 J).
  EXPECT_LT(e.drift("total"), 1e-8 * e.max("kinetic"));
  const Table m(slurp(dir_ / "out/momentum.csv"), kMomentumHeader);
  ASSERT_EQ(m.size(), 11u);
  // About the origin L = I w + c x p with p = 0; the principal axes are the
  // box's, I_yy = I_zz = m (1^2 + 0.2^2) / 12, so L = (0, I_yy, 3 I_zz).
  const double I = 40 * (1 + 0.04) / 12;
  EXPECT_NEAR(m(0, "ly"), I, 1e-12 * I);
  EXPECT_NEAR(m(0, "lz"), 3 * I, 1e-12 * I);
  EXPECT_LT(std::abs(m(0, "lx")), 1e-12 * I);
  for (const char* c : {"px", "py", "pz"}) EXPECT_LT(std::abs(m(0, c)), 1e-12 * I) << c;
  // The initial spin {"angular": w} about the centroid: kinetic 1/2 w.I w
  // (I_xx plays no part, w_x = 0) = 1/2 (1 I_yy + 9 I_zz) = 17.33 J, at rest shape.
  EXPECT_EQ(e(0, "t"), 0);
  EXPECT_NEAR(e(0, "kinetic"), 0.5 * 10 * I, 1e-12 * 0.5 * 10 * I);
  EXPECT_EQ(e(0, "elastic"), 0);
  // Measured: 4e-11 (of |L| = 11).
  for (const char* c : {"lx", "ly", "lz"}) EXPECT_LT(m.drift(c), 1e-8 * 3 * I) << c;
  for (const char* c : {"px", "py", "pz"}) EXPECT_LT(m.max(c), 1e-10) << c;
}

TEST_F(Cli, FreeBodyMomentumIsMassTimesVelocity) {
  write("scene.json", free_bar(R"({"velocity": [1, 2, 3]})",
                               R"({"method": "implicit-euler", "dt": 0.01, "newton": "full"})"));
  const Result r = bbfem("run scene.json --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  const Table m(slurp(dir_ / "out/momentum.csv"), kMomentumHeader);
  ASSERT_EQ(m.size(), 11u);
  const double mass = 1000 * 1 * 0.2 * 0.2;
  const std::array<double, 3> v = {1, 2, 3}, c = {0.5, 0.1, 0.1};
  const std::array<const char*, 3> p = {"px", "py", "pz"}, l = {"lx", "ly", "lz"};
  for (std::size_t row = 0; row < m.size(); ++row)
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(m(row, p[a]), mass * v[a], 1e-12 * mass * 3) << p[a] << " at row " << row;
      // L = x_c(t) x p = c x p: the centroid moves along p.
      const int b = (a + 1) % 3, d = (a + 2) % 3;
      EXPECT_NEAR(m(row, l[a]), mass * (c[b] * v[d] - c[d] * v[b]), 1e-11 * mass * 3) << l[a] << " at row " << row;
    }
  const Table e(slurp(dir_ / "out/energy.csv"), kEnergyHeader);
  // The initial velocity: 1/2 m |v|^2 = 280 J at t = 0.
  EXPECT_EQ(e(0, "t"), 0);
  EXPECT_NEAR(e(0, "kinetic"), 0.5 * mass * 14, 1e-12 * 0.5 * mass * 14);
  EXPECT_NEAR(e(e.size() - 1, "kinetic"), 0.5 * mass * 14, 1e-10 * mass);
  EXPECT_LT(e.max("elastic"), 1e-20);  // a rigid translation
}

TEST_F(Cli, DampedRunBooksTheDissipatedEnergy) {
  // Mass damping slows the spin down: the energy goes into `dissipated`,
  // integrated over ARKODE's steps, and total stays where it was.
  write("scene.json", free_bar(kSpin, R"({"method": "arkode", "rtol": 1e-8, "atol": 1e-10})",
                               R"(, "damping": {"mass": 2})"));
  const Result r = bbfem("run scene.json --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  const Table e(slurp(dir_ / "out/energy.csv"), kEnergyHeader);
  ASSERT_EQ(e.size(), 11u);
  const double total0 = e(0, "total");
  EXPECT_GT(e(e.size() - 1, "dissipated"), 0.8 * total0);  // measured 14.93 of 17.33 J
  for (std::size_t row = 1; row < e.size(); ++row)
    EXPECT_GT(e(row, "dissipated"), e(row - 1, "dissipated")) << row;
  // Measured: 1e-11 of total0.
  EXPECT_LT(e.drift("total"), 1e-8 * total0);
}

TEST_F(Cli, CorotatedStiffnessDampingIsBookedByIda) {
  // D(u) rotates with the elements: v . D(u) v along IDA's interpolant.
  write("scene.json", free_bar(kSpin, R"({"method": "ida", "rtol": 1e-6, "atol": 1e-9})",
                               R"(, "damping": {"mass": 1, "stiffness": 0.002})"));
  const Result r = bbfem("run scene.json --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  const Table e(slurp(dir_ / "out/energy.csv"), kEnergyHeader);
  ASSERT_EQ(e.size(), 11u);
  const double total0 = e(0, "total");
  EXPECT_GT(e(e.size() - 1, "dissipated"), 0.5 * total0);  // measured 10.94 of 17.33 J
  // Measured: 4.4e-6 of total0 (BDF2 at rtol 1e-6).
  EXPECT_LT(e.drift("total"), 1e-4 * total0);
  // Output times change neither IDA's steps nor the integral (only where
  // its last step is cut): one output at the end gives the same numbers.
  const Result once = bbfem("run scene.json --out once --set time.output_every=0.5");
  ASSERT_EQ(once.status, 0) << once.err;
  const Table e1(slurp(dir_ / "once/energy.csv"), kEnergyHeader);
  ASSERT_EQ(e1.size(), 2u);
  const double dissipated = e(e.size() - 1, "dissipated");
  EXPECT_NEAR(e1(1, "dissipated"), dissipated, 1e-12 * dissipated);
  EXPECT_NEAR(e1(1, "kinetic"), e(e.size() - 1, "kinetic"), 1e-12 * total0);
}

TEST_F(Cli, WorkOfTheLoadsIsBooked) {
  // A cantilever under a sudden tip load: it swings about its static
  // deflection; the loads' work f . u goes into kinetic and elastic energy.
  write("scene.json", R"({"mesh": {"box": {"size": [1, 0.2, 0.2], "cells": [4, 1, 1]}}, "degree": 2,
    "material": {"model": "corotational", "young": 1e5, "poisson": 0.3, "density": 1000},
    "fixed": [{"box": {"min": [-1e-9, -1, -1], "max": [1e-9, 1, 1]}}],
    "loads": [{"box": {"min": [0.999999, -1, -1], "max": [1.000001, 1, 1]}, "total_force": [0, 0, -10]}],
    "integrator": {"method": "arkode", "rtol": 1e-6, "atol": 1e-10},
    "time": {"end": 0.3, "output_every": 0.05}})");
  const Result r = bbfem("run scene.json --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  const Table e(slurp(dir_ / "out/energy.csv"), kEnergyHeader);
  ASSERT_EQ(e.size(), 7u);
  const double work = e.max("external_work");
  EXPECT_GT(work, 0.1);  // measured 0.57 J
  EXPECT_EQ(e.max("gravity"), 0);
  // total starts at 0; measured drift 3e-10 J.
  EXPECT_LT(e.drift("total"), 1e-7 * work);
}

TEST_F(Cli, CholmodRunMatchesKluWithinTheTolerance) {
  // The same ARKODE run with either solver of the effective matrix: the
  // solves agree to round-off, so the probes agree to the integration
  // tolerance (step selection may differ in the last bits).
  write("scene.json", R"({"mesh": {"box": {"size": [1, 0.2, 0.2], "cells": [6, 1, 1]}}, "degree": 2,
    "material": {"model": "corotational", "young": 1e5, "poisson": 0.3, "density": 1000},
    "gravity": [0, 0, -9.81], "fixed": [{"box": {"min": [-1e-9, -1, -1], "max": [1e-9, 1, 1]}}],
    "integrator": {"method": "arkode", "rtol": 1e-6, "atol": 1e-10},
    "time": {"end": 0.2, "output_every": 0.02},
    "probes": [{"name": "tip", "point": [1.0, 0.1, 0.1]}]})");
  const Result klu = bbfem("run scene.json --out klu --set integrator.linear_solver=klu");
  ASSERT_EQ(klu.status, 0) << klu.err;
  const Result cholmod = bbfem("run scene.json --out cholmod --set integrator.linear_solver=cholmod");
  ASSERT_EQ(cholmod.status, 0) << cholmod.err;
  const ProbeComparison c = compare_probes(dir_ / "klu/probes.csv", dir_ / "cholmod/probes.csv");
  ASSERT_EQ(c.rows, 11u);
  EXPECT_GT(c.scale, 1e-2);  // it does sag (measured 0.2 m)
  EXPECT_LT(c.diff, 1e-6 * c.scale);  // rtol; measured 1.4e-10
  const auto stats = nlohmann::json::parse(slurp(dir_ / "cholmod/stats.json"));
  EXPECT_EQ(stats["settings"]["linear_solver"], "cholmod");
  EXPECT_EQ(stats["settings"]["linear_solver_choice"], "given");
  // The default picks KLU for this bar (below 1,000 DOFs) and CHOLMOD from
  // 1,000 DOFs on (8 x 2 x 2 cells), and says so.
  const Result small = bbfem("run scene.json --out small --set time.end=0.02");
  ASSERT_EQ(small.status, 0) << small.err;
  const auto s = nlohmann::json::parse(slurp(dir_ / "small/stats.json"));
  EXPECT_EQ(s["settings"]["linear_solver"], "klu");
  EXPECT_EQ(s["settings"]["linear_solver_choice"], "auto");
  EXPECT_LT(s["mesh"]["dofs"].get<int>(), 1000);
  const Result big = bbfem("run scene.json --out big --set time.end=0.02 --set 'mesh.box.cells=[8,2,2]'");
  ASSERT_EQ(big.status, 0) << big.err;
  const auto l = nlohmann::json::parse(slurp(dir_ / "big/stats.json"));
  EXPECT_EQ(l["settings"]["linear_solver"], "cholmod");
  EXPECT_EQ(l["settings"]["linear_solver_choice"], "auto");
  EXPECT_EQ(l["linear_solver"]["name"], "cholmod (supernodal)");
  EXPECT_GE(l["mesh"]["dofs"].get<int>(), 1000);
  EXPECT_EQ(stats["linear_solver"]["name"], "cholmod (supernodal)");
  EXPECT_GT(stats["linear_solver"]["factorizations"].get<int>(), 0);
  EXPECT_TRUE(stats["linear_solver"].contains("fallbacks"));
  // The block DESIGN.md promises: name, factorizations, seconds_factorization,
  // solves, seconds_solve, iterations, fallbacks.
  for (const char* key : {"seconds_factorization", "seconds_solve", "solves", "iterations"})
    EXPECT_TRUE(stats["linear_solver"].contains(key)) << key;
  EXPECT_GT(stats["linear_solver"]["seconds_factorization"].get<double>(), 0);
  EXPECT_GT(stats["linear_solver"]["solves"].get<int>(), 0);
}

TEST_F(Cli, PcgRunMatchesKluWithinTheTolerance) {
  // The ARKODE run above and an implicit Euler one with pcg: the linear
  // solves stop at 1e-3 rtol (ARKODE) and 1e-2 tol (Newton) relative
  // residuals, and the probes agree with KLU's within the tolerances.
  const std::string scene = R"({"mesh": {"box": {"size": [1, 0.2, 0.2], "cells": [6, 1, 1]}}, "degree": 2,
    "material": {"model": "corotational", "young": 1e5, "poisson": 0.3, "density": 1000},
    "gravity": [0, 0, -9.81], "fixed": [{"box": {"min": [-1e-9, -1, -1], "max": [1e-9, 1, 1]}}],
    "time": {"end": 0.2, "output_every": 0.02},
    "probes": [{"name": "tip", "point": [1.0, 0.1, 0.1]}], )";
  for (const std::string integrator :
       {R"({"method": "arkode", "rtol": 1e-6, "atol": 1e-10})",
        R"({"method": "implicit-euler", "dt": 0.002, "newton": "full", "tol": 1e-8})"}) {
    SCOPED_TRACE(integrator);
    write("scene.json", scene + R"("integrator": )" + integrator + "}");
    const Result klu = bbfem("run scene.json --out klu");
    ASSERT_EQ(klu.status, 0) << klu.err;
    const Result pcg = bbfem("run scene.json --out pcg --set integrator.linear_solver=pcg");
    ASSERT_EQ(pcg.status, 0) << pcg.err;
    const ProbeComparison c = compare_probes(dir_ / "klu/probes.csv", dir_ / "pcg/probes.csv");
    ASSERT_EQ(c.rows, 11u);
    std::printf("pcg vs klu: probes %.2e apart, scale %.3f\n", c.diff, c.scale);
    EXPECT_GT(c.scale, 1e-2);
    EXPECT_LT(c.diff, 1e-6 * c.scale);
    const auto stats = nlohmann::json::parse(slurp(dir_ / "pcg/stats.json"));
    EXPECT_EQ(stats["settings"]["linear_solver"], "pcg");
    EXPECT_EQ(stats["linear_solver"]["name"].get<std::string>().rfind("pcg", 0), 0u);
    EXPECT_GT(stats["linear_solver"]["iterations"].get<long>(), 0);
    EXPECT_EQ(stats["linear_solver"]["preconditioner"], "jacobi");  // auto, for a time integrator
    EXPECT_TRUE(stats["linear_solver"].contains("fallbacks"));
  // The block DESIGN.md promises: name, factorizations, seconds_factorization,
  // solves, seconds_solve, iterations, fallbacks.
  for (const char* key : {"seconds_factorization", "seconds_solve", "solves", "iterations"})
    EXPECT_TRUE(stats["linear_solver"].contains(key)) << key;
  EXPECT_GT(stats["linear_solver"]["seconds_factorization"].get<double>(), 0);
  EXPECT_GT(stats["linear_solver"]["solves"].get<int>(), 0);
  }
  const char* chosen = bbfem::amg_available() ? "amg" : "ic";
  const Result given = bbfem(std::string("run scene.json --out given --set integrator.linear_solver=pcg") +
                             " --set integrator.preconditioner=" + chosen + " --set time.end=0.02");
  ASSERT_EQ(given.status, 0) << given.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "given/stats.json"))["linear_solver"]["preconditioner"], chosen);
}

TEST_F(Cli, StrainBeyondItsBoundIsADivergence) {
  // A clamped bar thrown at 1000 m/s: the elements at the clamp stretch
  // beyond 1000 % within the first output interval.
  write("scene.json", R"({"mesh": {"box": {"size": [1, 0.2, 0.2], "cells": [4, 1, 1]}}, "degree": 2,
    "material": {"model": "corotational", "young": 1e5, "poisson": 0.3, "density": 1000},
    "fixed": [{"box": {"min": [-1e-9, -1, -1], "max": [1e-9, 1, 1]}}],
    "initial": {"velocity": [1000, 0, 0]},
    "integrator": {"method": "implicit-euler", "dt": 0.001},
    "time": {"end": 0.1, "output_every": 0.01}})");
  const Result r = bbfem("run scene.json --out out");
  EXPECT_EQ(r.status >> 8, 1) << r.err;
  EXPECT_NE(r.err.find("diverged: strain"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("exceeds the bound 10"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("at t = 0.01 after 10 steps"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  const auto stats = nlohmann::json::parse(slurp(dir_ / "out/stats.json"));
  EXPECT_EQ(stats["completed"], false);
  EXPECT_NE(stats["error"].get<std::string>().find("strain"), std::string::npos);
  EXPECT_TRUE(stats["residual_norm"].is_number()) << stats["residual_norm"];  // of the last accepted step
  // The rows up to the failure stay, whole: t = 0 and the diverged t = 0.01.
  EXPECT_EQ(Table(slurp(dir_ / "out/energy.csv"), kEnergyHeader).size(), 2u);
  EXPECT_EQ(Table(slurp(dir_ / "out/momentum.csv"), kMomentumHeader).size(), 2u);
}

TEST_F(Cli, EnergyGrowthOfAnUndampedRunIsADivergence) {
  // BDF3 is not A-stable: on the imaginary axis of an undamped structure
  // its unresolved modes grow (why IDA's max_order defaults to 2). A
  // vibrating cantilever at loose tolerance gains more than 5 % of its energy
  // with atol_velocity = atol (measured: steps of 2 ms). Its default here,
  // 48 times larger, lets IDA take steps of 0.3 s, where BDF3 damps those
  // modes instead (measured: the energy falls by a quarter in 5 s).
  write("scene.json", R"({"mesh": {"box": {"size": [1, 0.2, 0.2], "cells": [4, 1, 1]}}, "degree": 2,
    "material": {"model": "linear", "young": 1e5, "poisson": 0.3, "density": 1000},
    "fixed": [{"box": {"min": [-1e-9, -1, -1], "max": [1e-9, 1, 1]}}],
    "initial": {"velocity": [0, 0, 1]},
    "integrator": {"method": "ida", "rtol": 1e-2, "atol": 1e-2, "atol_velocity": 1e-2, "max_order": 3},
    "time": {"end": 5, "output_every": 0.05}})");
  const Result r = bbfem("run scene.json --out out");
  EXPECT_EQ(r.status >> 8, 1) << r.err;
  EXPECT_NE(r.err.find("diverged: the energy of an undamped scene grew"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("ida: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" steps ("), std::string::npos) << r.err;
  const auto stats = nlohmann::json::parse(slurp(dir_ / "out/stats.json"));
  EXPECT_EQ(stats["completed"], false);
  EXPECT_NE(stats["error"].get<std::string>().find("energy"), std::string::npos);
  EXPECT_TRUE(stats["residual_norm"].is_number()) << stats["residual_norm"];
  const Table e(slurp(dir_ / "out/energy.csv"), kEnergyHeader);
  ASSERT_GE(e.size(), 2u);
  EXPECT_LT(e(e.size() - 1, "t"), 5.0);
  // Stopped at the first output beyond the bound: 5 % of the largest energy
  // in play, at least the initial kinetic energy.
  EXPECT_GT(e(e.size() - 1, "total") - e(0, "total"), 0.05 * e(0, "total"));
  // The same scene with the default BDF2 completes.
  const Result ok = bbfem("run scene.json --out out2 --set integrator.max_order=2 --set time.end=1");
  EXPECT_EQ(ok.status, 0) << ok.err;
}

// ---- IDA and ARKODE end to end ----

/// A clamped bar sagging under gravity for 0.2 s, output every 0.03 s (the
/// last output clipped to the end), two probes.
std::string sagging_bar(const std::string& method) {
  return R"({"mesh": {"box": {"size": [1, 0.2, 0.2], "cells": [4, 1, 1]}}, "degree": 2,
    "material": {"model": "corotational", "young": 1e5, "poisson": 0.3, "density": 1000},
    "gravity": [0, 0, -9.81], "fixed": [{"box": {"min": [-1e-9, -1, -1], "max": [1e-9, 1, 1]}}],
    "integrator": {"method": ")" + method + R"(", "rtol": 1e-4, "atol": 1e-6},
    "time": {"end": 0.2, "output_every": 0.03},
    "probes": [{"name": "tip", "point": [1.0, 0.1, 0.1]}, {"name": "middle", "point": [0.5, 0.1, 0.2]}]})";
}

/// Runs the sagging bar with `method` and checks the output folder.
void check_sundials_run(const fs::path& out, const std::string& method) {
  // t = 0, then k * 0.03 (not accumulated) for k = 1..6, then the end.
  std::vector<double> times = {0.0};
  for (int k = 1; k <= 6; ++k) times.push_back(k * 0.03);
  times.push_back(0.2);
  const auto probes = csv_rows(slurp(out / "probes.csv"));
  ASSERT_EQ(probes.size(), 2 * times.size());
  for (std::size_t k = 0; k < times.size(); ++k) {
    EXPECT_EQ(std::stod(probes[2 * k][0]), times[k]) << "row " << 2 * k;  // exact, not near
    EXPECT_EQ(std::stod(probes[2 * k + 1][0]), times[k]) << "row " << 2 * k + 1;
    EXPECT_EQ(probes[2 * k][1], "tip");
    EXPECT_EQ(probes[2 * k + 1][1], "middle");
  }
  EXPECT_EQ(std::stod(probes[1][4]), 0);  // at rest at t = 0
  EXPECT_LT(std::stod(probes[probes.size() - 2][4]), -1e-3);  // the tip sags
  const Table solver(slurp(out / "solver.csv"),
                     "t,steps,newton_iterations,last_step,svd_fallbacks,inverted,step_cuts,order");
  ASSERT_EQ(solver.size(), times.size());
  for (std::size_t k = 0; k < times.size(); ++k) {
    EXPECT_EQ(solver(k, "t"), times[k]) << k;
    if (k > 0) {
      EXPECT_GE(solver(k, "steps"), solver(k - 1, "steps")) << k;
      EXPECT_GT(solver(k, "last_step"), 0) << k;
      // IDA's BDF order (max_order 2 by default); ARKODE's table order.
      if (method == "ida") {
        EXPECT_GE(solver(k, "order"), 1) << k;
        EXPECT_LE(solver(k, "order"), 2) << k;
      } else {
        EXPECT_EQ(solver(k, "order"), 4) << k;
      }
    }
    EXPECT_EQ(solver(k, "inverted"), 0) << k;
    EXPECT_EQ(solver(k, "step_cuts"), 0) << k;  // IDA and ARKODE cut their own steps
  }
  const auto stats = nlohmann::json::parse(slurp(out / "stats.json"));
  EXPECT_EQ(stats["method"], method);
  EXPECT_EQ(stats["completed"], true);
  EXPECT_FALSE(stats.contains("error"));
  const auto& c = stats["counters"];
  EXPECT_EQ(c["steps"].get<double>(), solver(solver.size() - 1, "steps"));
  EXPECT_GT(c["steps"].get<long>(), 0);
  EXPECT_GE(c["newton_iterations"].get<long>(), c["steps"].get<long>());
  EXPECT_GT(c["residual_evaluations"].get<long>(), 0);
  EXPECT_GT(c["linear_setups"].get<long>(), 0);
  EXPECT_GE(c["rotation_updates"].get<long>(), c["residual_evaluations"].get<long>());
  for (const char* k : {"jacobian_evaluations", "convergence_failures", "svd_fallbacks", "singular_rotations"})
    EXPECT_TRUE(c.contains(k)) << k;
  EXPECT_EQ(c["step_cuts"], 0);
  // The default velocity tolerance, atol * c / h: c = sqrt((lambda + 2 mu) /
  // rho) = sqrt(1e5 * 0.7 / (1.3 * 0.4) / 1000) m/s, h = (6 sqrt(2) V)^(1/3)
  // of the mean tet volume V = 0.04 / 24.
  const auto& settings = stats["settings"];
  const double c_p = std::sqrt(1e5 * 0.7 / (1.3 * 0.4) / 1000), h = std::cbrt(6 * std::sqrt(2.0) * 0.04 / 24);
  EXPECT_NEAR(settings["atol_velocity"].get<double>(), 1e-6 * c_p / h, 1e-12 * c_p / h);
  EXPECT_EQ(settings["atol_velocity_rule"].get<std::string>().rfind("default: atol * c / h", 0), 0u);
  EXPECT_EQ(settings["max_steps"], 1000000);
  EXPECT_EQ(settings["min_step"], 0);
  EXPECT_EQ(Table(slurp(out / "energy.csv"), kEnergyHeader).size(), times.size());
  EXPECT_EQ(Table(slurp(out / "momentum.csv"), kMomentumHeader).size(), times.size());
}

/// Asking for more accuracy than doubles carry makes SUNDIALS fail in its
/// first step (IDA_TOO_MUCH_ACC / ARK_TOO_MUCH_ACC): exit status 1, the
/// SUNDIALS function named, and the t = 0 rows kept.
void check_sundials_failure(const Result& r, const fs::path& out, const std::string& function) {
  EXPECT_EQ(r.status >> 8, 1) << r.err;
  EXPECT_NE(r.err.find(function), std::string::npos) << r.err;
  const auto stats = nlohmann::json::parse(slurp(out / "stats.json"));
  EXPECT_EQ(stats["completed"], false);
  ASSERT_TRUE(stats.contains("error"));
  EXPECT_NE(stats["error"].get<std::string>().find(function + " failed"), std::string::npos) << stats["error"];
  const auto probes = csv_rows(slurp(out / "probes.csv"));
  ASSERT_GE(probes.size(), 2u);
  EXPECT_EQ(std::stod(probes[0][0]), 0);
  EXPECT_LT(probes.size(), 16u);  // not every output time
}

TEST_F(Cli, IdaRunWritesEveryOutputTimeAndItsCounters) {
  write("scene.json", sagging_bar("ida"));
  const Result r = bbfem("run scene.json --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  check_sundials_run(dir_ / "out", "ida");
  const Result bad = bbfem("run scene.json --out bad --set integrator.rtol=1e-30 --set integrator.atol=1e-30");
  check_sundials_failure(bad, dir_ / "bad", "IDASolve");
}

TEST_F(Cli, ArkodeRunWritesEveryOutputTimeAndItsCounters) {
  write("scene.json", sagging_bar("arkode"));
  const Result r = bbfem("run scene.json --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  check_sundials_run(dir_ / "out", "arkode");
  const Result bad = bbfem("run scene.json --out bad --set integrator.rtol=1e-30 --set integrator.atol=1e-30");
  check_sundials_failure(bad, dir_ / "bad", "ARKStepEvolve");
}

// ---- Generalized-alpha end to end ----

TEST_F(Cli, GeneralizedAlphaRunWritesTheOutputsAndBooksTheEnergy) {
  // A linear clamped bar released under gravity with mass damping, dt
  // 0.01 to 0.5 s: at rho_inf = 1 (the implicit midpoint rule) the booked
  // dissipation is exactly what the scheme takes out of a linear system,
  // so energy.csv's total stays at 0 to round-off.
  const auto scene = [](const std::string& rho_inf) {
    return R"({"mesh": {"box": {"size": [1, 0.2, 0.2], "cells": [4, 1, 1]}}, "degree": 2,
      "material": {"model": "linear", "young": 1e6, "poisson": 0.3, "density": 1000},
      "damping": {"mass": 0.5}, "gravity": [0, 0, -9.81],
      "fixed": [{"box": {"min": [-1e-9, -1, -1], "max": [1e-9, 1, 1]}}],
      "integrator": {"method": "generalized-alpha", "dt": 0.01)" + rho_inf + R"(},
      "time": {"end": 0.5, "output_every": 0.05},
      "probes": [{"name": "tip", "point": [1.0, 0.1, 0.1]}], "output": {"vtu": true}})";
  };
  write("scene.json", scene(R"(, "rho_inf": 1)"));
  const Result r = bbfem("run scene.json --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("generalized-alpha: 50 steps"), std::string::npos) << r.out;
  const auto probes = csv_rows(slurp(dir_ / "out/probes.csv"));
  ASSERT_EQ(probes.size(), 11u);
  EXPECT_EQ(probes[0][1], "tip");
  EXPECT_LT(std::stod(probes.back()[4]), -0.3);  // the tip falls (measured -0.68 m at 0.5 s)
  const Table e(slurp(dir_ / "out/energy.csv"), kEnergyHeader);
  ASSERT_EQ(e.size(), 11u);
  for (std::size_t row = 1; row < e.size(); ++row)
    EXPECT_GT(e(row, "dissipated"), e(row - 1, "dissipated")) << row;
  const double scale = e.max("kinetic") + e.max("elastic");
  EXPECT_GT(e(e.size() - 1, "dissipated"), 0.01 * scale);
  EXPECT_LT(e.drift("total"), 1e-11 * scale);  // measured 1.4e-13 of it
  EXPECT_EQ(Table(slurp(dir_ / "out/momentum.csv"), kMomentumHeader).size(), 11u);
  const Table solver(slurp(dir_ / "out/solver.csv"),
                     "t,steps,newton_iterations,last_step,svd_fallbacks,inverted,step_cuts,order");
  ASSERT_EQ(solver.size(), 11u);
  EXPECT_EQ(solver(10, "steps"), 50);
  EXPECT_EQ(solver(10, "last_step"), 0.01);
  EXPECT_EQ(solver(10, "step_cuts"), 0);
  EXPECT_EQ(solver(10, "order"), 2);
  EXPECT_TRUE(fs::exists(dir_ / "out/frames/frame_00010.vtu"));
  EXPECT_TRUE(fs::exists(dir_ / "out/series.pvd"));
  const auto stats = nlohmann::json::parse(slurp(dir_ / "out/stats.json"));
  EXPECT_EQ(stats["method"], "generalized-alpha");
  EXPECT_EQ(stats["completed"], true);
  EXPECT_EQ(stats["last_order"], 2);
  const auto& settings = stats["settings"];
  EXPECT_EQ(settings["rho_inf"], 1.0);
  EXPECT_EQ(settings["alpha_m"], 0.5);
  EXPECT_EQ(settings["alpha_f"], 0.5);
  EXPECT_EQ(settings["gamma"], 0.5);
  EXPECT_EQ(settings["beta"], 0.25);
  EXPECT_EQ(settings["dt"], 0.01);
  EXPECT_EQ(settings["newton"], "full");
  // The default "auto": KLU below 1,000 DOFs.
  EXPECT_EQ(settings["linear_solver"], "klu");
  EXPECT_EQ(settings["linear_solver_choice"], "auto");
  EXPECT_EQ(settings["newton_matrix"].get<std::string>().rfind("lagged", 0), 0u) << settings["newton_matrix"];
  const auto& c = stats["counters"];
  EXPECT_EQ(c["steps"], 50);
  EXPECT_GE(c["newton_iterations"].get<long>(), 50);
  EXPECT_EQ(c["linear_setups"], 1);  // a linear material: factored once
  EXPECT_EQ(c["convergence_failures"], 0);

  // The default rho_inf, and a bad one named.
  write("default.json", scene(""));
  const Result d = bbfem("run default.json --out default --set output.vtu=false");
  ASSERT_EQ(d.status, 0) << d.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "default/stats.json"))["settings"]["rho_inf"], 0.9);
  const Result bad = bbfem("run scene.json --out bad --set integrator.rho_inf=1.5");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.err.find("integrator.rho_inf: must be in [0, 1], got 1.5"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
}

// ---- Accuracy of the solves ----

/// The README's needle: 10 x 0.01 x 0.01 m steel, clamped, 10 kN along its
/// axis on the end face; kappa_1 of its stiffness is about 8e13.
std::string needle(const std::string& box) {
  return R"({"mesh": {"box": {"size": [10, 0.01, 0.01], )" + box + R"(}}, "degree": 2,
    "material": {"model": "linear", "young": 2e11, "poisson": 0.3, "density": 7800},
    "fixed": [{"box": {"min": [-1e-9, -1, -1], "max": [1e-9, 1, 1]}}],
    "loads": [{"box": {"min": [9.999, -1, -1], "max": [10.001, 1, 1]}, "total_force": [10000, 0, 0]}],
    "integrator": {"method": "static"},
    "probes": [{"name": "tip", "point": [10, 0.005, 0.005]}]})";
}

TEST_F(Cli, IllConditionedStaticSolveWarnsAndReportsItsAccuracy) {
  write("scene.json", needle(R"("cells": [20, 1, 1])"));
  const Result r = bbfem("run scene.json --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("bbfem: warning: the linear solves guarantee only 1 significant digit"), std::string::npos)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;  // once
  const auto stats = nlohmann::json::parse(slurp(dir_ / "out/stats.json"));
  const auto& ls = stats["linear_solver"];
  EXPECT_EQ(ls["checked_solves"], 1);
  EXPECT_EQ(ls["refinements"], 0);
  EXPECT_GT(ls["max_backward_error"].get<double>(), 0);
  EXPECT_LT(ls["max_backward_error"].get<double>(), 1e-15);
  EXPECT_GT(ls["condition_estimate"].get<double>(), 1e13);
  EXPECT_EQ(ls["condition_estimates"], 1);
  EXPECT_GT(ls["forward_error_bound"].get<double>(), 1e-3);
  EXPECT_GT(stats["residual_norm"].get<double>(), 0);
  // The mirrored split of 20 x 2 x 2 cells: no lateral displacement.
  write("mirrored.json", needle(R"("cells": [20, 2, 2], "split": "mirrored")"));
  ASSERT_EQ(bbfem("run mirrored.json --out mirrored").status, 0);
  const auto tip = csv_rows(slurp(dir_ / "mirrored/probes.csv")).at(0);
  const double ux = std::stod(tip[2]), uy = std::stod(tip[3]), uz = std::stod(tip[4]);
  EXPECT_NEAR(ux, 5e-3, 2.5e-5);  // F L / (E A), 0.2 % stiffer through the clamp
  EXPECT_LT(std::abs(uy), 1e-5 * ux);
  EXPECT_LT(std::abs(uz), 1e-5 * ux);
}

TEST_F(Cli, WellConditionedSolvesDoNotWarn) {
  const Result r = bbfem("run '" + kScenes + "cantilever_tip_load.json' --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  const auto ls = nlohmann::json::parse(slurp(dir_ / "out/stats.json"))["linear_solver"];
  EXPECT_LT(ls["forward_error_bound"].get<double>(), 1e-3);
}

TEST_F(Cli, DynamicRunsReportTheResidualOfTheirLastStep) {
  // residual_norm = ||M a + D v + f(u) - f_ext|| at the last accepted step,
  // against the bar's weight m g = 40 kg x 9.81 m/s^2.
  write("scene.json", sagging_bar("ida"));
  const double weight = 40 * 9.81;
  struct Case {
    std::string integrator;
    double bound;  // relative to the weight; 0: null (no residual)
  };
  const Case cases[] = {{R"({"method": "implicit-euler", "dt": 0.005, "newton": "full", "tol": 1e-10})", 1e-8},
                        {R"({"method": "implicit-euler", "dt": 0.005})", 1e-2},  // the linearization's error
                        {R"({"method": "ida", "rtol": 1e-4, "atol": 1e-6})", 1e-3},
                        {R"({"method": "generalized-alpha", "dt": 0.005, "tol": 1e-10})", 1e-8},
                        {R"({"method": "arkode", "rtol": 1e-4, "atol": 1e-6})", 0}};
  int k = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.integrator);
    const std::string out = "out" + std::to_string(k++);
    const Result r = bbfem("run scene.json --out " + out + " --set time.end=0.03 --set 'integrator=" + c.integrator + "'");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto stats = nlohmann::json::parse(slurp(dir_ / out / "stats.json"));
    ASSERT_TRUE(stats.contains("residual_norm"));
    const auto& ls = stats["linear_solver"];
    EXPECT_GT(ls["checked_solves"].get<long>(), 0);
    EXPECT_LE(ls["checked_solves"].get<long>(), ls["solves"].get<long>());
    EXPECT_LT(ls["max_backward_error"].get<double>(), 1e-14);
    EXPECT_GT(ls["condition_estimate"].get<double>(), 1);
    EXPECT_GE(ls["condition_estimates"].get<int>(), 1);
    if (c.bound == 0) {
      EXPECT_TRUE(stats["residual_norm"].is_null()) << stats["residual_norm"];
      continue;
    }
    const double residual = stats["residual_norm"].get<double>();
    std::printf("%s: residual_norm %.3e N (%.2e of the weight)\n", c.integrator.c_str(), residual,
                residual / weight);
    EXPECT_GT(residual, 0);
    EXPECT_LT(residual, c.bound * weight);
  }
}

TEST_F(Cli, AGivenVelocityToleranceIsUsedAndReported) {
  write("scene.json", sagging_bar("ida"));
  expect_clean_failure(bbfem("run scene.json --out out --set integrator.atol_velocity=-1"),
                       "scene.json: integrator.atol_velocity: must be > 0, got -1");
  const Result r = bbfem("run scene.json --out out --set integrator.atol_velocity=2e-4");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto stats = nlohmann::json::parse(slurp(dir_ / "out/stats.json"));
  EXPECT_EQ(stats["settings"]["atol_velocity"], 2e-4);
  EXPECT_EQ(stats["settings"]["atol_velocity_rule"], "given");
}

TEST_F(Cli, SpentStepBudgetEndsWithStatus1AndNamesMaxSteps) {
  for (const std::string method : {"ida", "arkode"}) {
    write("scene.json", sagging_bar(method));
    const std::string out = "out_" + method;
    const Result r = bbfem("run scene.json --out " + out + " --set integrator.max_steps=5");
    EXPECT_EQ(r.status >> 8, 1) << r.err;
    EXPECT_NE(r.err.find("the step budget of 5 steps (max_steps, counted over the whole run) is spent; raise "
                         "integrator.max_steps"),
              std::string::npos)
        << r.err;
    const auto stats = nlohmann::json::parse(slurp(dir_ / out / "stats.json"));
    EXPECT_EQ(stats["completed"], false);
    EXPECT_EQ(stats["counters"]["steps"], 5);
    EXPECT_NE(stats["error"].get<std::string>().find("max_steps"), std::string::npos) << stats["error"];
    EXPECT_EQ(stats["settings"]["max_steps"], 5);
  }
}

TEST_F(Cli, RunsThatCannotFitTheirStepBudgetAreRefusedUpFront) {
  // ARKODE with max_step 1e-12 stepped until killed; now nothing runs.
  write("scene.json", sagging_bar("arkode"));
  expect_clean_failure(bbfem("run scene.json --out out --set integrator.max_step=1e-12"),
                       "scene.json: integrator.max_steps: time.end / max_step = 0.2 / 1e-12 needs at least "
                       "200000000000 steps, more than the step budget of 1000000");
  write("euler.json", free_bar(kSpin, R"({"method": "implicit-euler", "dt": 0.001, "max_steps": 499})"));
  expect_clean_failure(bbfem("run euler.json --out out"),
                       "euler.json: integrator.max_steps: time.end / dt = 0.5 / 0.001 needs 500 steps, more than "
                       "the step budget of 499; raise integrator.max_steps or integrator.dt");
  const Result fits = bbfem("run euler.json --out out --set integrator.max_steps=500");
  ASSERT_EQ(fits.status, 0) << fits.err;
  const auto stats = nlohmann::json::parse(slurp(dir_ / "out/stats.json"));
  EXPECT_EQ(stats["counters"]["steps"], 500);
  EXPECT_EQ(stats["settings"]["max_steps"], 500);
  const Table solver(slurp(dir_ / "out/solver.csv"),
                     "t,steps,newton_iterations,last_step,svd_fallbacks,inverted,step_cuts,order");
  ASSERT_EQ(solver.size(), 11u);
  EXPECT_EQ(solver(10, "steps"), 500);
  EXPECT_EQ(solver(10, "step_cuts"), 0);
  EXPECT_EQ(solver(10, "order"), 1);  // backward Euler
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

// ---- Static equilibrium with large deformation ----

/// `run` on examples/scenes/large_deflection.json, the elastica's
/// cantilever: L = 1, 0.02 x 0.02, E = 1e9, nu = 0 (EI = 13.33 N m^2), P2
/// 20 x 1 x 1 cells, clamped at x = 0, a dead tip load P = k EI / L^2 in -z
/// over the end face, the tip probe at the end face's centre (as in
/// test_elastica), without frames unless `extra` asks for them.
std::string large_deflection(double k, const std::string& out, const std::string& extra = "") {
  const double EI = 1e9 * 0.02 * 0.02 * 0.02 * 0.02 / 12;
  std::ostringstream s;
  s.precision(17);
  s << "run '" << kScenes << "large_deflection.json' --out " << out << " --set 'loads[0].total_force=[0,0,"
    << -k * EI << "]' --set output.vtu=false " << extra;
  return s.str();
}

TEST_F(Cli, StaticCorotationalCantileverMatchesTheElastica) {
  // Mattiasson 1981, Table I (dead tip load): tip deflection v / L and
  // shortening u / L at k = P L^2 / EI.
  struct Row { double k, vertical, shortening; };
  for (const Row& ref : {Row{1, 0.30172, 0.05643}, Row{2, 0.49346, 0.16064}, Row{5, 0.71379, 0.38763}}) {
    const Result r = bbfem(large_deflection(ref.k, "out"));
    ASSERT_EQ(r.status, 0) << r.err;
    const auto probes = csv_rows(slurp(dir_ / "out/probes.csv"));  // t,probe,ux,uy,uz
    ASSERT_EQ(probes.size(), 1u);
    EXPECT_EQ(probes[0][0], "0");
    EXPECT_EQ(probes[0][1], "tip");
    const double v = -std::stod(probes[0][4]), u = -std::stod(probes[0][2]);
    std::printf("k = %g: v/L = %.5f (Mattiasson %.5f, %.2f %%), u/L = %.5f (Mattiasson %.5f, %.2f %%)\n", ref.k,
                v, ref.vertical, 100 * (v / ref.vertical - 1), u, ref.shortening, 100 * (u / ref.shortening - 1));
    // The bounds of test_elastica for this mesh (measured there 0.07-0.19 %
    // and 0.19-0.48 %): the error is the mesh's, it falls tenfold on 40
    // cells; Newton's own error (relative residual 1e-9) is far below.
    EXPECT_LT(std::abs(v / ref.vertical - 1), 0.005);
    EXPECT_LT(std::abs(u / ref.shortening - 1), 0.01);

    const auto stats = nlohmann::json::parse(slurp(dir_ / "out/stats.json"));
    EXPECT_EQ(stats["method"], "static");
    EXPECT_EQ(stats["completed"], true);
    EXPECT_FALSE(stats.contains("error"));
    EXPECT_EQ(stats["load_factor"], 1.0);
    EXPECT_EQ(stats["settings"]["material"], "corotational");
    EXPECT_EQ(stats["settings"]["load_steps"], 1);  // the default
    EXPECT_EQ(stats["settings"]["max_newton_iterations"], 50);
    EXPECT_EQ(stats["settings"]["tangent"], "exact");
    const auto& c = stats["counters"];
    EXPECT_EQ(c["step_cuts"], 0);
    EXPECT_EQ(c["steps"], 1);
    EXPECT_GT(c["newton_iterations"].get<int>(), 2);
    EXPECT_LE(c["newton_iterations"].get<int>(), 50);
    EXPECT_GE(c["linear_setups"].get<int>(), 1);
    EXPECT_LE(c["linear_setups"].get<int>(), c["newton_iterations"].get<int>() + 1);
    EXPECT_GE(c["rotation_updates"].get<long>(), c["newton_iterations"].get<long>());
    EXPECT_LT(stats["relative_residual"].get<double>(), 1e-8);
    EXPECT_LT(stats["residual_norm"].get<double>(), 1e-8 * ref.k * 13.34);
    // One equilibrium: the elastic energy is below half the work of the
    // load, as the bent beam stiffens (v grows slower than P).
    const Table e(slurp(dir_ / "out/energy.csv"), kEnergyHeader);
    ASSERT_EQ(e.size(), 1u);
    EXPECT_GT(e(0, "elastic"), 0);
    EXPECT_LT(e(0, "elastic"), 0.5 * e(0, "external_work"));
    EXPECT_NEAR(e(0, "external_work"), ref.k * 1e9 * 1.6e-7 / 12 * v, 2e-3 * e(0, "external_work"));
    const Table path(slurp(dir_ / "out/load_steps.csv"), "load_factor,newton_iterations,residual_norm,tip_ux,tip_uy,tip_uz");
    ASSERT_EQ(path.size(), 1u);
    EXPECT_EQ(path(0, "load_factor"), 1.0);
    EXPECT_EQ(path(0, "tip_uz"), std::stod(probes[0][4]));
  }
}

TEST_F(Cli, StaticLoadStepsAndCutsAreCounted) {
  // k = 5 with at most 15 Newton iterations per increment: the increments
  // of half the load fail and are cut (in one increment Newton needs ~34).
  ASSERT_EQ(bbfem(large_deflection(5, "one")).status, 0);
  const Result r = bbfem(large_deflection(5, "cut", "--set integrator.load_steps=2 --set integrator.max_newton_iterations=15"));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto stats = nlohmann::json::parse(slurp(dir_ / "cut/stats.json"));
  EXPECT_EQ(stats["settings"]["load_steps"], 2);
  const int cuts = stats["counters"]["step_cuts"];
  EXPECT_GE(cuts, 1);
  EXPECT_EQ(stats["counters"]["steps"], 2 + cuts);  // each cut turns one increment into two
  const Table path(slurp(dir_ / "cut/load_steps.csv"), "load_factor,newton_iterations,residual_norm,tip_ux,tip_uy,tip_uz");
  ASSERT_EQ(path.size(), static_cast<std::size_t>(2 + cuts));
  bool half = false;
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(path(i, "load_factor"), path(i - 1, "load_factor"));
    }
    EXPECT_LE(path(i, "newton_iterations"), 15);
    half = half || path(i, "load_factor") == 0.5;
  }
  EXPECT_TRUE(half);  // the nominal load factors are reached
  EXPECT_EQ(path(path.size() - 1, "load_factor"), 1.0);
  // The same equilibrium as in one increment.
  const auto one = csv_rows(slurp(dir_ / "one/probes.csv")), cut = csv_rows(slurp(dir_ / "cut/probes.csv"));
  ASSERT_EQ(one.size(), 1u);
  ASSERT_EQ(cut.size(), 1u);
  for (int c : {2, 3, 4}) EXPECT_NEAR(std::stod(cut[0][c]), std::stod(one[0][c]), 1e-8) << c;
  EXPECT_NE(r.out.find("cuts"), std::string::npos) << r.out;
}

TEST_F(Cli, StaticFailureKeepsTheEquilibriumReached) {
  // The warped tangent converges linearly: 3 iterations per increment are
  // too few even at 1/1024 of the load once the beam bends a little.
  const Result r = bbfem(large_deflection(1, "out", "--set integrator.tangent=warped "
                                        "--set integrator.max_newton_iterations=3 --set output.vtu=true"));
  ASSERT_TRUE(WIFEXITED(r.status));
  EXPECT_EQ(WEXITSTATUS(r.status), 1) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("reached load factor"), std::string::npos) << r.err;
  const auto stats = nlohmann::json::parse(slurp(dir_ / "out/stats.json"));
  EXPECT_EQ(stats["completed"], false);
  const std::string error = stats["error"];
  const double lambda = stats["load_factor"];
  EXPECT_LT(lambda, 1);
  std::ostringstream reached;
  reached << "reached load factor " << lambda << " of 1";
  EXPECT_NE(error.find(reached.str()), std::string::npos) << error;
  EXPECT_GE(stats["counters"]["step_cuts"].get<int>(), 10);  // cut to the floor: max_cuts 10
  EXPECT_EQ(stats["settings"]["max_load_step_cuts"], 10);
  // What it has: the probe row and the frame of the last equilibrium, the load path to it.
  const auto probes = csv_rows(slurp(dir_ / "out/probes.csv"));
  ASSERT_EQ(probes.size(), 1u);
  const double tip_uz = std::stod(probes[0][4]);
  EXPECT_TRUE(fs::exists(dir_ / "out/frames/frame_00000.vtu"));
  const Table path(slurp(dir_ / "out/load_steps.csv"), "load_factor,newton_iterations,residual_norm,tip_ux,tip_uy,tip_uz");
  EXPECT_EQ(path.size(), stats["counters"]["steps"].get<std::size_t>());
  if (lambda > 0) {
    ASSERT_GE(path.size(), 1u);
    EXPECT_EQ(path(path.size() - 1, "load_factor"), lambda);
    EXPECT_EQ(path(path.size() - 1, "tip_uz"), tip_uz);
    EXPECT_LT(tip_uz, 0);
  }
}

TEST_F(Cli, LoadStepsIsAStaticKey) {
  expect_clean_failure(bbfem("run '" + kScenes + "cantilever.json' --out out --set integrator.method=ida "
                             "--set integrator.load_steps=4"),
                       "integrator.load_steps: does not apply to method 'ida'");
  expect_clean_failure(bbfem("run '" + kScenes + "cantilever.json' --out out --set integrator.load_steps=0"),
                       "integrator.load_steps: must be an integer >= 1, got 0");
  expect_clean_failure(bbfem("run '" + kScenes + "cantilever.json' --out out --set integrator.load_steps=1.5"),
                       "integrator.load_steps: expected an integer, got number 1.5");
}

TEST_F(Cli, UsageErrors) {
  const Result r = bbfem("frobnicate");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("frobnicate"), std::string::npos);
  EXPECT_NE(bbfem("run").status, 0);
  EXPECT_NE(bbfem("run a.json --out").status, 0);
}

}  // namespace

namespace {

/// The unit cube as an OFF surface (12 triangles, outward normals).
const char* kCubeOff = R"(OFF
8 12 0
0 0 0
1 0 0
1 1 0
0 1 0
0 0 1
1 0 1
1 1 1
0 1 1
3 0 2 1
3 0 3 2
3 4 5 6
3 4 6 7
3 0 1 5
3 0 5 4
3 1 2 6
3 1 6 5
3 2 3 7
3 2 7 6
3 3 0 4
3 3 4 7
)";

}  // namespace

// `bbfem mesh --seed N` through the program: the same seed writes the same
// file byte for byte (the library test checks that another seed gives
// another mesh).
TEST_F(Cli, MeshCommandWithASeedIsByteForByteRepeatable) {
  write("cube.off", kCubeOff);
  const Result a = bbfem("mesh cube.off --out a.mesh --cell-size 0.3 --seed 3");
  if (a.status != 0 && a.err.find("needs CGAL") != std::string::npos) GTEST_SKIP() << "this build has no CGAL";
  ASSERT_EQ(a.status, 0) << a.err;
  const Result b = bbfem("mesh cube.off --out b.mesh --cell-size 0.3 --seed 3");
  ASSERT_EQ(b.status, 0) << b.err;
  const std::string first = slurp(dir_ / "a.mesh"), second = slurp(dir_ / "b.mesh");
  EXPECT_GT(first.size(), 100u);
  EXPECT_EQ(first, second);
}
