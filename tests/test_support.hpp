// Helpers shared by the test programs: a scratch folder per test and
// reproducible random draws.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cctype>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

namespace bbfem_test {

/// The whole content of a file ("" when it cannot be opened).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A folder <temp>/<name>_<pid> of this test program, emptied. The process
/// id keeps two runs on one machine (two build trees, or ctest -j) from
/// sharing, and removing, each other's folders. Every such folder is removed
/// when the program ends with all its tests passed, and kept to look at
/// otherwise.
inline std::filesystem::path process_dir(const std::string& name) {
  struct Cleanup : ::testing::Environment {
    std::vector<std::filesystem::path> dirs;
    void TearDown() override {
      if (!::testing::UnitTest::GetInstance()->Passed()) return;
      for (const auto& d : dirs) {
        std::error_code ec;
        std::filesystem::remove_all(d, ec);
      }
    }
  };
  static Cleanup* cleanup = [] {
    auto* c = new Cleanup;
    ::testing::AddGlobalTestEnvironment(c);  // gtest owns it and tears it down after the last test
    return c;
  }();
  const auto dir = std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  cleanup->dirs.push_back(dir);
  return dir;
}

/// The scratch folder of the running test:
/// <temp>/bbfem_<prefix>_<suite>_<test>_<pid>. The process id keeps two
/// suites (or two builds) running at once apart; the folder is emptied.
inline std::filesystem::path scratch_dir(const std::string& prefix) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "_" + info->name();
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  const auto dir = std::filesystem::temp_directory_path() /
                   ("bbfem_" + prefix + "_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// A vector of n values uniform in [-1, 1], like Eigen's Random but drawn
/// from std::mt19937 with the given seed, so the values do not depend on
/// which tests ran before (Eigen's Random uses the global std::rand).
inline Eigen::VectorXd random_vector(Eigen::Index n, std::uint32_t seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v[i] = u(gen);
  return v;
}

/// A seeded random rotation (uniform on SO(3) via a normalised Gaussian
/// quaternion), replacing Eigen's UnitRandom.
inline Eigen::Matrix3d random_rotation(std::uint32_t seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Quaterniond q;
  q.coeffs() << g(gen), g(gen), g(gen), g(gen);
  return q.normalized().toRotationMatrix();
}

}  // namespace bbfem_test
