// Long runs through the bbfem program: a run stopped by SIGTERM at a random
// moment exits with status 3 after its checkpoint, and `--resume` finishes
// it with every CSV row once (the fixed-step methods: byte for byte the
// uninterrupted run's files, frames and series.pvd included; IDA and ARKODE,
// which restart from the checkpointed state: the same rows at the same times,
// values within their tolerance). Truncated and bit-flipped checkpoints are
// refused, naming the file and the reason, and the previous valid one is
// used; a checkpoint of another scene is refused and nothing is changed.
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
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;

constexpr int kInterrupted = 3;  // README: the status of a run stopped by SIGINT / SIGTERM

fs::path fresh_dir(const std::string& name) { return bbfem_test::process_dir("bbfem_test_cli_checkpoint_" + name); }

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_text(const fs::path& p, const std::string& s) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << s;
}

using bbfem_test::Result;
using bbfem_test::bbfem;

/// A corotational cantilever falling under gravity, 6 P2 cells, 60 output times.
std::string scene(const std::string& integrator, bool vtu) {
  return R"({
  "mesh": {"box": {"size": [1.0, 0.1, 0.1], "cells": [6, 1, 1]}},
  "material": {"model": "corotational", "young": 1e5, "poisson": 0.3, "density": 1000},
  "gravity": [0, 0, -9.81],
  "fixed": [{"box": {"min": [-1e-9, -1, -1], "max": [1e-9, 1, 1]}}],
  "integrator": )" + integrator + R"(,
  "time": {"end": 0.6, "output_every": 0.01},
  "probes": [{"name": "tip", "point": [1.0, 0.05, 0.05]}, {"name": "mid", "point": [0.5, 0.05, 0.05]}],
  "output": {"vtu": )" + (vtu ? "true" : "false") + "}\n}\n";
}

std::vector<std::vector<double>> numeric_rows(const std::string& csv) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream fields(line);
    std::string f;
    while (std::getline(fields, f, ',')) {
      char* end = nullptr;
      const double x = std::strtod(f.c_str(), &end);
      row.push_back(end != f.c_str() ? x : std::nan(""));  // a probe name: NaN
    }
    rows.push_back(row);
  }
  return rows;
}

/// Times (first column) never decrease, and each time has `per_time` rows.
void expect_whole_rows_once(const std::string& csv, std::size_t per_time, std::size_t times, const std::string& what) {
  const auto rows = numeric_rows(csv);
  ASSERT_EQ(rows.size(), per_time * times) << what;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (k % per_time == 0 && k > 0) {
      EXPECT_GT(rows[k][0], rows[k - 1][0]) << what << " row " << k;
    } else if (k % per_time != 0) {
      EXPECT_EQ(rows[k][0], rows[k - 1][0]) << what << " row " << k;
    }
  }
  EXPECT_EQ(csv.back(), '\n') << what;
}

const std::vector<std::string> kCsvs = {"probes.csv", "energy.csv", "momentum.csv", "reactions.csv", "solver.csv"};

/// Uninterrupted into ref/, interrupted at a random moment into cut/ and
/// resumed; returns whether the signal stopped it (rather than the end).
bool interrupt_and_resume(const fs::path& root, const std::string& integrator, bool vtu) {
  write_text(root / "scene.json", scene(integrator, vtu));
  const Result ref = bbfem(root, {"run", "scene.json", "--out", "ref"});
  EXPECT_EQ(ref.status, 0) << ref.err;
  std::random_device rd;
  const double fraction = std::uniform_real_distribution<double>(0.15, 0.85)(rd);
  const Result cut = bbfem(root, {"run", "scene.json", "--out", "cut", "--checkpoint-every", "0.05"},
                           fraction * ref.seconds);
  std::printf("%s: uninterrupted %.2f s; SIGTERM after %.2f s (%.0f %%): status %d\n", integrator.c_str(),
              ref.seconds, fraction * ref.seconds, 100 * fraction, cut.status);
  const bool interrupted = cut.status == kInterrupted;
  if (interrupted) {
    EXPECT_NE(cut.err.find("interrupted by SIGTERM"), std::string::npos) << cut.err;
    const nlohmann::json stats = nlohmann::json::parse(read_text(root / "cut" / "stats.json"));
    EXPECT_EQ(stats["completed"], false);
    EXPECT_EQ(stats["interrupted"], "SIGTERM");
    EXPECT_TRUE(fs::exists(root / stats["checkpoint"].get<std::string>()));
    const std::size_t written = numeric_rows(read_text(root / "cut" / "energy.csv")).size();
    EXPECT_LT(written, 61u);
    std::printf("  stopped with %zu of 61 energy rows\n", written);
  } else {
    EXPECT_EQ(cut.status, 0) << cut.err;  // it ended before the signal came
  }
  // A crash in the middle of a write would leave a partial row: resume cuts it.
  std::ofstream(root / "cut" / "probes.csv", std::ios::app) << "0.99,ti";
  std::ofstream(root / "cut" / "energy.csv", std::ios::app) << "0.99,1.5,";
  const Result resumed = bbfem(root, {"run", "scene.json", "--resume", "cut"});
  EXPECT_EQ(resumed.status, 0) << resumed.err;
  const nlohmann::json stats = nlohmann::json::parse(read_text(root / "cut" / "stats.json"));
  EXPECT_EQ(stats["completed"], true);
  EXPECT_EQ(stats["sessions"], 2);
  for (const std::string& f : kCsvs)
    expect_whole_rows_once(read_text(root / "cut" / f), f == "probes.csv" ? 2 : 1, 61, f);
  return interrupted;
}

TEST(CliCheckpoint, FixedStepRunsResumeBitwiseAfterSigterm) {
  for (const std::string method : {"implicit-euler", "generalized-alpha"}) {
    const fs::path root = fresh_dir(method);
    const bool vtu = method == "generalized-alpha";
    interrupt_and_resume(root, R"({"method": ")" + method + R"(", "dt": 0.004})", vtu);
    for (const std::string& f : kCsvs)
      EXPECT_EQ(read_text(root / "cut" / f), read_text(root / "ref" / f)) << method << ": " << f;
    // The whole run's counters, as the uninterrupted run's.
    const auto ref = nlohmann::json::parse(read_text(root / "ref" / "stats.json"));
    const auto cut = nlohmann::json::parse(read_text(root / "cut" / "stats.json"));
    EXPECT_EQ(cut["counters"]["steps"], ref["counters"]["steps"]) << method;
    EXPECT_EQ(cut["counters"]["newton_iterations"], ref["counters"]["newton_iterations"]) << method;
    if (vtu) {
      EXPECT_EQ(read_text(root / "cut" / "series.pvd"), read_text(root / "ref" / "series.pvd"));
      int frames = 0;
      for (const auto& e : fs::directory_iterator(root / "ref" / "frames")) {
        ++frames;
        EXPECT_EQ(read_text(root / "cut" / "frames" / e.path().filename()), read_text(e.path()))
            << e.path().filename();
      }
      EXPECT_EQ(frames, 61);
    }
  }
}

TEST(CliCheckpoint, AFixedStepRunStopsAfterItsCurrentStepBetweenOutputTimes) {
  // Two output intervals of 75 steps: the signal stops the run after the
  // step it is in, not at the next output time, with the checkpoint there.
  const fs::path root = fresh_dir("between");
  write_text(root / "scene.json", scene(R"({"method": "implicit-euler", "dt": 0.004})", false));
  const std::vector<std::string> sparse = {"--set", "time.output_every=0.3"};
  auto args = [&](std::vector<std::string> a) {
    a.insert(a.end(), sparse.begin(), sparse.end());
    return a;
  };
  const Result ref = bbfem(root, args({"run", "scene.json", "--out", "ref"}));
  ASSERT_EQ(ref.status, 0) << ref.err;
  const Result cut = bbfem(root, args({"run", "scene.json", "--out", "cut"}), 0.6 * ref.seconds);
  ASSERT_EQ(cut.status, kInterrupted) << cut.err;
  const auto stopped = nlohmann::json::parse(read_text(root / "cut" / "stats.json"));
  const double t = stopped["end_time"].get<double>();
  std::printf("stopped at t = %.4g (outputs every 0.3)\n", t);
  EXPECT_GT(t, 0);
  EXPECT_GT(std::abs(t - 0.3 * std::round(t / 0.3)), 1e-6) << "stopped at an output time";
  const Result resumed = bbfem(root, args({"run", "scene.json", "--resume", "cut"}));
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  const auto stats = nlohmann::json::parse(read_text(root / "cut" / "stats.json"));
  EXPECT_EQ(stats["resumed"]["t"].get<double>(), t);
  EXPECT_EQ(stats["counters"]["steps"], 150);
  for (const std::string& f : kCsvs) EXPECT_EQ(read_text(root / "cut" / f), read_text(root / "ref" / f)) << f;
}

TEST(CliCheckpoint, AdaptiveRunsResumeWithinTheirTolerance) {
  for (const std::string method : {"ida", "arkode"}) {
    const fs::path root = fresh_dir(method);
    const double rtol = 1e-6;
    interrupt_and_resume(root, R"({"method": ")" + method + R"(", "rtol": 1e-6, "atol": 1e-9})", false);
    // The integrator restarts at the checkpoint: the same rows at the same
    // times, values that differ by the integration error only.
    const auto ref = numeric_rows(read_text(root / "ref" / "probes.csv"));
    const auto cut = numeric_rows(read_text(root / "cut" / "probes.csv"));
    ASSERT_EQ(cut.size(), ref.size());
    double scale = 0, worst = 0;
    for (std::size_t k = 0; k < ref.size(); ++k) {
      EXPECT_EQ(cut[k][0], ref[k][0]) << method << " row " << k;
      for (int c = 2; c < 5; ++c) {
        scale = std::max(scale, std::abs(ref[k][c]));
        worst = std::max(worst, std::abs(cut[k][c] - ref[k][c]));
      }
    }
    std::printf("%s: largest probe difference %.3e m of %.3e m\n", method.c_str(), worst, scale);
    EXPECT_GT(scale, 0.1);
    EXPECT_LE(worst, 100 * rtol * scale) << method;
  }
}

TEST(CliCheckpoint, ASecondSignalEndsTheRunAtOnce) {
  // SIGINT and SIGTERM back to back (two kinds, so the kernel does not merge
  // them): the first asks for a checkpoint at the next output time, the
  // second, arriving before it, ends the process by its default action.
  const fs::path root = fresh_dir("twice");
  write_text(root / "scene.json", scene(R"({"method": "implicit-euler", "dt": 0.004})", false));
  // 0.05 s into a run of some seconds (time.end 3 s: 750 steps).
  const Result r = bbfem(root, {"run", "scene.json", "--out", "o", "--set", "time.end=3"}, 0.05, {SIGINT, SIGTERM});
  EXPECT_TRUE(r.status == -SIGINT || r.status == -SIGTERM) << "status " << r.status << "\n" << r.err;
  EXPECT_TRUE(fs::exists(root / "o" / "energy.csv")) << "stopped before the run started";
  EXPECT_FALSE(fs::exists(root / "o" / "checkpoints")) << "a checkpoint was written";
}

TEST(CliCheckpoint, RefusesBadCheckpointsAndFallsBackToThePreviousOne) {
  const fs::path root = fresh_dir("corrupt");
  write_text(root / "scene.json", scene(R"({"method": "implicit-euler", "dt": 0.004})", false));
  ASSERT_EQ(bbfem(root, {"run", "scene.json", "--out", "ref"}).status, 0);
  // Checkpoints at 0.4, 0.5 and 0.6 s are kept (the last 3).
  const Result run = bbfem(root, {"run", "scene.json", "--out", "cut", "--checkpoint-every", "0.1"});
  ASSERT_EQ(run.status, 0) << run.err;
  const fs::path dir = root / "cut" / "checkpoints";
  for (int n : {1, 2, 3}) EXPECT_FALSE(fs::exists(dir / ("ckpt-" + std::to_string(n) + ".bin"))) << n;
  for (int n : {4, 5, 6}) ASSERT_TRUE(fs::exists(dir / ("ckpt-" + std::to_string(n) + ".bin"))) << n;
  // The newest truncated, the one before bit-flipped: the third is used.
  const std::string newest = read_text(dir / "ckpt-6.bin");
  write_text(dir / "ckpt-6.bin", newest.substr(0, newest.size() - 100));
  std::string flipped = read_text(dir / "ckpt-5.bin");
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x10);
  write_text(dir / "ckpt-5.bin", flipped);

  // Another scene first: every checkpoint refused, nothing changed.
  std::vector<std::string> before;
  for (const std::string& f : kCsvs) before.push_back(read_text(root / "cut" / f));
  const Result other = bbfem(root, {"run", "scene.json", "--out", "cut", "--resume", "--set", "material.young=2e5"});
  EXPECT_EQ(other.status, 1);
  EXPECT_NE(other.err.find("ckpt-4.bin: the checkpoint belongs to another scene"), std::string::npos) << other.err;
  EXPECT_NE(other.err.find("no valid checkpoint to resume from"), std::string::npos) << other.err;
  for (std::size_t k = 0; k < kCsvs.size(); ++k) EXPECT_EQ(read_text(root / "cut" / kCsvs[k]), before[k]) << kCsvs[k];

  const Result resumed = bbfem(root, {"run", "scene.json", "--out", "cut", "--resume"});
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("ckpt-6.bin: truncated checkpoint"), std::string::npos) << resumed.err;
  EXPECT_NE(resumed.err.find("ckpt-5.bin: checkpoint checksum mismatch"), std::string::npos) << resumed.err;
  const auto stats = nlohmann::json::parse(read_text(root / "cut" / "stats.json"));
  EXPECT_NE(stats["resumed"]["checkpoint"].get<std::string>().find("ckpt-4.bin"), std::string::npos);
  EXPECT_NEAR(stats["resumed"]["t"].get<double>(), 0.4, 1e-9);
  for (const std::string& f : kCsvs) EXPECT_EQ(read_text(root / "cut" / f), read_text(root / "ref" / f)) << f;
}

TEST(CliCheckpoint, RefusesTheCheckpointOfAChangedMeshFile) {
  // The same scene text, its mesh file changed under it (one vertex moved).
  const fs::path root = fresh_dir("mesh");
  const std::string mesh = read_text(BBFEM_TEST_DATA_DIR "/good/cube_commented.mesh");
  write_text(root / "cube.mesh", mesh);
  write_text(root / "scene.json", R"({
  "mesh": {"file": "cube.mesh"},
  "material": {"model": "corotational", "young": 1e5, "poisson": 0.3, "density": 1000},
  "gravity": [0, 0, -9.81],
  "fixed": [{"box": {"min": [-1e-9, -1, -1], "max": [1e-9, 2, 2]}}],
  "integrator": {"method": "implicit-euler", "dt": 0.005},
  "time": {"end": 0.05, "output_every": 0.01}
})");
  const Result run = bbfem(root, {"run", "scene.json", "--out", "o", "--checkpoint-every", "0.02"});
  ASSERT_EQ(run.status, 0) << run.err;
  const std::size_t at = mesh.find("1 1 1 0");
  ASSERT_NE(at, std::string::npos);
  write_text(root / "cube.mesh", mesh.substr(0, at) + "1 1 1.001 0" + mesh.substr(at + 7));
  const std::string energy = read_text(root / "o" / "energy.csv");
  const Result resumed = bbfem(root, {"run", "scene.json", "--resume", "o"});
  EXPECT_EQ(resumed.status, 1);
  EXPECT_NE(resumed.err.find("ckpt-2.bin: the checkpoint belongs to another mesh"), std::string::npos) << resumed.err;
  EXPECT_EQ(read_text(root / "o" / "energy.csv"), energy);
  // The mesh put back: accepted.
  write_text(root / "cube.mesh", mesh);
  EXPECT_EQ(bbfem(root, {"run", "scene.json", "--resume", "o"}).status, 0);
  EXPECT_EQ(read_text(root / "o" / "energy.csv"), energy);
}

TEST(CliCheckpoint, BadOptionsAreOneClearLine) {
  const fs::path root = fresh_dir("options");
  write_text(root / "scene.json", scene(R"({"method": "implicit-euler", "dt": 0.004})", false));
  for (const std::string bad : {"0", "-1", "x", "nan"}) {
    const Result r = bbfem(root, {"run", "scene.json", "--out", "o", "--checkpoint-every", bad});
    EXPECT_EQ(r.status, 1) << bad;
    EXPECT_NE(r.err.find("--checkpoint-every"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(root / "o"));
  // A static scene has no time to checkpoint in.
  const Result st = bbfem(root, {"run", "scene.json", "--out", "o", "--checkpoint-every", "0.1", "--set",
                                 "integrator={\"method\": \"static\"}"});
  EXPECT_EQ(st.status, 1);
  EXPECT_NE(st.err.find("need a time-dependent scene, not 'static'"), std::string::npos) << st.err;
  EXPECT_FALSE(fs::exists(root / "o"));
  // Nothing to resume from: an error naming the folder.
  fs::create_directories(root / "empty");
  const Result none = bbfem(root, {"run", "scene.json", "--resume", "empty"});
  EXPECT_EQ(none.status, 1);
  EXPECT_NE(none.err.find("empty/checkpoints: no checkpoint to resume from"), std::string::npos) << none.err;
}

}  // namespace
