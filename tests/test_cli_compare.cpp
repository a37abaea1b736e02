// `bbfem compare` end to end on a tiny vibrating cantilever: the measured
// convergence orders of the fixed-step methods (implicit Euler 1,
// generalized-alpha 2: Hughes, The Finite Element Method, ch. 9; Chung &
// Hulbert 1993), the adaptive methods' errors against their tolerance, the
// output files, the cached reference, and the errors of its options and keys.
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using bbfem_test::slurp;

struct Result {
  int status = 0;
  std::string out, err;
};

Result run_bbfem(const fs::path& dir, const std::string& args) {
  const std::string cmd = "cd '" + dir.string() + "' && '" BBFEM_BIN_DIR "/bbfem' " + args +
                          " > stdout.txt 2> stderr.txt";
  Result r;
  r.status = std::system(cmd.c_str());
  r.out = slurp(dir / "stdout.txt");
  r.err = slurp(dir / "stderr.txt");
  return r;
}

// A clamped P2 cantilever (0.5 x 0.05 x 0.05, E = 1e7, rho = 1000: first
// bending period about 0.31 s by Euler-Bernoulli) starting at rest as gravity
// switches on, lightly stiffness-damped, over half a period. The steps
// resolve the first mode (T / dt = 100 ... 1700), where the orders show.
const char* kScene = R"({
  "mesh": {"box": {"size": [0.5, 0.05, 0.05], "cells": [4, 1, 1]}}, "degree": 2,
  "material": {"model": "corotational", "young": 1e7, "poisson": 0.3, "density": 1000},
  "damping": {"stiffness": 1e-3},
  "gravity": [0, 0, -9.81], "fixed": [{"box": {"min": [-1e-9, -1, -1], "max": [1e-9, 1, 1]}}],
  "integrator": {"method": "ida", "rtol": 1e-4, "atol": 1e-7},
  "time": {"end": 0.15, "output_every": 0.015},
  "probes": [{"name": "tip", "point": [0.5, 0.025, 0.025]}],
  "compare": {
    "implicit-euler": {"dt": [0.003, 0.0015, 0.00075, 0.000375, 0.0001875]},
    "generalized-alpha": {"dt": [0.005, 0.0025, 0.00125, 0.000625, 0.0003125]},
    "ida": {"rtol": [1e-3, 1e-4, 1e-5, 1e-6, 1e-7]},
    "arkode": {"rtol": [1e-3, 1e-4, 1e-5, 1e-6, 1e-7]},
    "repeats": 1
  }
})";

const char* kColumns = "method,variant,setting,steps,newton_iters,jac_evals,lin_setups,rotation_updates,wall_s,err_probe,err_final";

struct Row {
  std::string method, variant, setting;
  std::vector<std::string> fields;
  double err() const { return fields[9].empty() ? NAN : std::stod(fields[9]); }
  double value() const { return std::stod(setting.substr(setting.find('=') + 1)); }  // dt or rtol
};

std::vector<Row> read_rows(const std::string& csv) {
  std::vector<Row> rows;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    Row r;
    std::stringstream s(line);
    std::string field;
    while (std::getline(s, field, ',')) r.fields.push_back(field);
    if (!line.empty() && line.back() == ',') r.fields.push_back("");
    r.method = r.fields.at(0);
    r.variant = r.fields.at(1);
    r.setting = r.fields.at(2);
    rows.push_back(r);
  }
  return rows;
}

/// The rows of one sweep, in file order.
std::vector<Row> sweep(const std::vector<Row>& rows, const std::string& method, const std::string& variant) {
  std::vector<Row> out;
  for (const Row& r : rows)
    if (r.method == method && r.variant == variant) out.push_back(r);
  return out;
}

/// Least-squares slope of log(err) against log(dt).
double measured_order(const std::vector<Row>& rows) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(rows.size());
  for (const Row& r : rows) {
    const double x = std::log(r.value()), y = std::log(r.err());
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

/// The study's checks, each on the output of one full compare run in `dir`
/// (ctest runs every TEST in its own process, so the expensive study runs
/// once, in one TEST, and these are its parts).
void check_columns_table_and_plot(const fs::path& dir, const Result& first) {
  const std::string csv = slurp(dir / "out/work_precision.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), kColumns);
  const std::vector<Row> rows = read_rows(csv);
  ASSERT_EQ(rows.size(), 40u);  // 4 methods x 2 variants x 5 settings
  for (const Row& r : rows) {
    ASSERT_EQ(r.fields.size(), 11u) << r.setting;
    EXPECT_GT(std::stol(r.fields[3]), 0) << r.method << " " << r.setting;                     // steps
    EXPECT_GE(std::stol(r.fields[4]), std::stol(r.fields[3])) << r.method << " " << r.setting;  // Newton >= steps
    EXPECT_GT(std::stod(r.fields[8]), 0) << r.method << " " << r.setting;                     // wall_s
    EXPECT_GT(r.err(), 0) << r.method << " " << r.setting;
    EXPECT_GT(std::stod(r.fields[10]), 0) << r.method << " " << r.setting;
  }
  for (const char* v : {"linearized", "full"}) EXPECT_EQ(sweep(rows, "implicit-euler", v).size(), 5u) << v;
  for (const char* v : {"rho_inf=1", "rho_inf=0.5"}) EXPECT_EQ(sweep(rows, "generalized-alpha", v).size(), 5u) << v;
  for (const char* v : {"max_order=2", "max_order=5"}) EXPECT_EQ(sweep(rows, "ida", v).size(), 5u) << v;
  for (const char* v : {"ARKODE_ESDIRK436L2SA_6_3_4", "ARKODE_ARK324L2SA_DIRK_4_2_3"})
    EXPECT_EQ(sweep(rows, "arkode", v).size(), 5u) << v;
  // Implicit Euler takes exactly end / dt steps.
  EXPECT_EQ(sweep(rows, "implicit-euler", "full")[0].fields[3], "50");

  const std::string svg = slurp(dir / "out/work_precision.svg");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(svg.find("generalized-alpha rho_inf=0.5"), std::string::npos);  // a legend entry
  EXPECT_NE(svg.find("wall time of the integration [s]"), std::string::npos);
  const std::string md = slurp(dir / "out/work_precision.md");
  EXPECT_NE(md.find("err_probe <= 1e-03: fastest"), std::string::npos) << md;
  EXPECT_NE(first.out.find("err_probe <= 1e-02: fastest"), std::string::npos);
  // One progress line per run.
  EXPECT_NE(first.err.find("[40/40] arkode ARKODE_ARK324L2SA_DIRK_4_2_3 rtol=1e-07: "), std::string::npos)
      << first.err;
}

void check_fixed_step_orders(const fs::path& dir) {
  const std::vector<Row> rows = read_rows(slurp(dir / "out/work_precision.csv"));
  for (const char* v : {"linearized", "full"}) {
    const double p = measured_order(sweep(rows, "implicit-euler", v));
    std::cout << "implicit-euler " << v << ": order " << p << "\n";
    EXPECT_GE(p, 0.8) << v;
    EXPECT_LE(p, 1.2) << v;
  }
  for (const char* v : {"rho_inf=1", "rho_inf=0.5"}) {
    const double p = measured_order(sweep(rows, "generalized-alpha", v));
    std::cout << "generalized-alpha " << v << ": order " << p << "\n";
    EXPECT_GE(p, 1.8) << v;
    EXPECT_LE(p, 2.2) << v;
  }
}

void check_adaptive_errors_fall(const fs::path& dir) {
  const std::vector<Row> rows = read_rows(slurp(dir / "out/work_precision.csv"));
  for (const auto& [method, variant] : std::vector<std::pair<std::string, std::string>>{
           {"ida", "max_order=2"}, {"ida", "max_order=5"},
           {"arkode", "ARKODE_ESDIRK436L2SA_6_3_4"}, {"arkode", "ARKODE_ARK324L2SA_DIRK_4_2_3"}}) {
    const std::vector<Row> s = sweep(rows, method, variant);
    ASSERT_EQ(s.size(), 5u);
    // rtol 1e-3 -> 1e-7: at least two decades of error, and tighter never worse by more than 2x.
    EXPECT_LT(s.back().err(), 1e-2 * s.front().err()) << method << " " << variant;
    for (std::size_t k = 1; k < s.size(); ++k)
      EXPECT_LT(s[k].err(), 2 * s[k - 1].err()) << method << " " << variant << " " << s[k].setting;
  }
}

fs::path only_file(const fs::path& folder) {
  for (const auto& e : fs::directory_iterator(folder)) return e.path();
  return {};
}

void check_reference_cache(const fs::path& dir, const Result& first) {
  EXPECT_NE(first.err.find("cached the reference in"), std::string::npos) << first.err;
  EXPECT_NE(first.out.find("checked against ida max_order=5"), std::string::npos);
  const fs::path cached = only_file(dir / "cache");
  ASSERT_FALSE(cached.empty());
  const std::string bytes = slurp(cached);
  const auto before = fs::last_write_time(cached);

  // A second compare (restricted to IDA, a two-setting sweep) reuses it:
  // the file is untouched and IDA's errors are the first study's.
  const Result again = run_bbfem(dir, "compare tiny.json --out again --cache cache --methods ida "
                                      "--set 'compare.ida.rtol=[1e-3,1e-5]'");
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_NE(again.err.find("reusing the cached reference"), std::string::npos) << again.err;
  EXPECT_EQ(again.err.find("computing the reference"), std::string::npos) << again.err;
  EXPECT_EQ(fs::last_write_time(cached), before);
  EXPECT_TRUE(slurp(cached) == bytes);
  const std::vector<Row> first_rows = read_rows(slurp(dir / "out/work_precision.csv"));
  const std::vector<Row> rows = read_rows(slurp(dir / "again/work_precision.csv"));
  ASSERT_EQ(rows.size(), 4u);  // 2 max orders x 2 tolerances
  EXPECT_EQ(rows[0].fields[9], sweep(first_rows, "ida", "max_order=2")[0].fields[9]);
  EXPECT_EQ(rows[1].fields[9], sweep(first_rows, "ida", "max_order=2")[2].fields[9]);

  // A corrupted cache file is recomputed, with a note, to the same numbers
  // (the file differs only in the reference's wall time).
  std::string broken = bytes;
  broken[broken.size() / 2] ^= 0x5a;
  std::ofstream(cached, std::ios::binary | std::ios::trunc) << broken;
  const Result repaired = run_bbfem(dir, "compare tiny.json --out repaired --cache cache --methods ida "
                                         "--set 'compare.ida.rtol=[1e-3]'");
  ASSERT_EQ(repaired.status, 0) << repaired.err;
  EXPECT_NE(repaired.err.find("fails its checksum (corrupted); recomputing it"), std::string::npos) << repaired.err;
  EXPECT_NE(repaired.err.find("cached the reference in"), std::string::npos) << repaired.err;
  EXPECT_EQ(slurp(cached).size(), bytes.size());
  const std::vector<Row> repaired_rows = read_rows(slurp(dir / "repaired/work_precision.csv"));
  ASSERT_EQ(repaired_rows.size(), 2u);
  EXPECT_EQ(repaired_rows[0].fields[9], rows[0].fields[9]);

  // A scene with another solution gets another cache file.
  const Result other = run_bbfem(dir, "compare tiny.json --out other --cache cache --methods ida "
                                      "--set 'compare.ida.rtol=[1e-3]' --set time.end=0.06");
  ASSERT_EQ(other.status, 0) << other.err;
  EXPECT_NE(other.err.find("computing the reference"), std::string::npos) << other.err;
  EXPECT_EQ(std::distance(fs::directory_iterator(dir / "cache"), fs::directory_iterator{}), 2);
}

void check_failed_run_row(const fs::path& dir) {
  // rtol 1e-30 is below what IDA can meet: it fails in IDASolve.
  const Result r = run_bbfem(dir, "compare tiny.json --out failed --cache cache --methods ida "
                                  "--set 'compare.ida={\"max_order\": [2], \"rtol\": [1e-3, 1e-30]}'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("[2/2] ida max_order=2 rtol=1e-30: FAILED"), std::string::npos) << r.err;
  const std::vector<Row> rows = read_rows(slurp(dir / "failed/work_precision.csv"));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_GT(rows[0].err(), 0);
  ASSERT_EQ(rows[1].fields.size(), 11u);
  for (std::size_t k : {8u, 9u, 10u}) EXPECT_EQ(rows[1].fields[k], "") << k;
  EXPECT_NE(slurp(dir / "failed/work_precision.md").find("- failed: ida max_order=2 rtol=1e-30: "), std::string::npos);
}

TEST(CompareStudy, OrdersFilesAndTheCachedReferenceOnATinyCantilever) {
  const fs::path dir = bbfem_test::scratch_dir("cli_compare");
  std::ofstream(dir / "tiny.json") << kScene;
  const Result first = run_bbfem(dir, "compare tiny.json --out out --cache cache");
  std::cout << first.out;
  ASSERT_EQ(first.status, 0) << first.err;
  {
    SCOPED_TRACE("columns, table and plot");
    check_columns_table_and_plot(dir, first);
  }
  {
    SCOPED_TRACE("fixed-step orders");
    check_fixed_step_orders(dir);
  }
  {
    SCOPED_TRACE("adaptive errors");
    check_adaptive_errors_fall(dir);
  }
  {
    SCOPED_TRACE("reference cache");
    check_reference_cache(dir, first);
  }
  {
    SCOPED_TRACE("failed run");
    check_failed_run_row(dir);
  }
  fs::remove_all(dir);
}

class CompareErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = bbfem_test::scratch_dir("cli_compare");
    std::ofstream(dir_ / "tiny.json") << kScene;
  }
  void TearDown() override { fs::remove_all(dir_); }
  /// Status 1, one line on stderr naming `what`, no output folder, no cache.
  void expect_clean_failure(const std::string& args, const std::string& what) {
    const Result r = run_bbfem(dir_, "compare tiny.json --out out --cache cache " + args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << args;
    EXPECT_FALSE(fs::exists(dir_ / "cache")) << args;
  }
  fs::path dir_;
};

TEST_F(CompareErrors, BadKeysAndOptionsAreNamed) {
  expect_clean_failure("--set 'compare.ida.rtl=[1e-3]'", "tiny.json: compare.ida.rtl: unknown key");
  expect_clean_failure("--set 'compare.ida.rtol=[1e-3,-1]'", "tiny.json: compare.ida.rtol[1]: must be > 0");
  expect_clean_failure("--set 'compare.ida.rtol=1e-3'", "tiny.json: compare.ida.rtol: expected a non-empty array");
  expect_clean_failure("--set 'compare.methods=[\"static\"]'", "tiny.json: compare.methods[0]: compare needs a time integrator");
  expect_clean_failure("--set 'compare.arkode.table=[\"ARKODE_NOPE\"]'", "tiny.json: compare.arkode.table: unknown implicit Butcher table 'ARKODE_NOPE'");
  expect_clean_failure("--set compare.colour=1", "tiny.json: compare.colour: unknown key");
  expect_clean_failure("--methods ida,rk4", "--methods: unknown method 'rk4'");
  expect_clean_failure("--set 'compare.methods=[\"ida\"]' --methods arkode", "--methods: 'arkode' is not in");
  expect_clean_failure("--set 'probes=[]'", "tiny.json: probes: compare measures the probe displacements");
}

TEST_F(CompareErrors, AnUntrustedReferenceStopsTheStudy) {
  // At rtol 1e-3 ARKODE and IDA disagree far beyond 1e-5: no study on that.
  const Result r = run_bbfem(dir_, "compare tiny.json --out out --cache cache --set compare.reference.rtol=1e-3");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("error: tiny.json: compare.reference.rtol: the reference (arkode ARKODE_ESDIRK436L2SA_6_3_4 "
                       "rtol=0.001) and ida max_order=5 rtol=0.001 disagree by err_probe"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("[1/"), std::string::npos) << r.err;  // no sweep ran
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  EXPECT_FALSE(fs::exists(dir_ / "cache"));
}

TEST_F(CompareErrors, RunIgnoresTheCompareBlock) {
  const Result r = run_bbfem(dir_, "run tiny.json --out out --set time.end=0.03");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "out/probes.csv"));
}

}  // namespace
