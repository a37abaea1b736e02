// Replays every file of fuzz/corpus/<reader>/ (the fuzzers' seeds and the
// inputs that once crashed them) through the fuzz target bodies of
// fuzz/fuzz_targets.hpp in the normal test build: each input must be read
// or rejected with a one-line std::runtime_error, and a mesh that is read
// must round-trip through the writers. The fuzzers themselves need clang
// and are built only with -DBBFEM_BUILD_FUZZERS=ON.
#include "../fuzz/fuzz_targets.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using bbfem::fuzz::Outcome;

const fs::path kCorpusDir = fs::path(BBFEM_SOURCE_DIR) / "fuzz" / "corpus";

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file()) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::string contents(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct Reader {
  const char* name;
  Outcome (*run)(const std::uint8_t*, std::size_t);
};

const Reader kReaders[] = {
    {"medit", bbfem::fuzz::run_medit},
    {"gmsh", bbfem::fuzz::run_gmsh},
    {"tetgen", bbfem::fuzz::run_tetgen},
    {"vtu", bbfem::fuzz::run_vtu},
    {"veg", bbfem::fuzz::run_veg},
};

class FuzzCorpus : public ::testing::TestWithParam<Reader> {};

TEST_P(FuzzCorpus, EveryInputIsReadOrRejectedCleanly) {
  const fs::path dir = kCorpusDir / GetParam().name;
  ASSERT_TRUE(fs::is_directory(dir)) << dir;
  const std::vector<fs::path> files = files_in(dir);
  EXPECT_GE(files.size(), 3u) << "too few seeds in " << dir;
  int meshes = 0;
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    const std::string data = contents(file);
    try {
      const Outcome outcome =
          GetParam().run(reinterpret_cast<const std::uint8_t*>(data.data()), data.size());
      meshes += outcome == Outcome::mesh;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "fuzz target failed: " << e.what();
    } catch (...) {
      ADD_FAILURE() << "fuzz target threw something that is not a std::exception";
    }
  }
  // The seeds include valid meshes: a reader that rejects everything would
  // pass the loop above.
  EXPECT_GE(meshes, 1) << "no input of " << dir << " was read as a mesh";
}

TEST(FuzzCorpusFolders, EveryReaderHasACorpusFolder) {
  std::vector<std::string> folders;
  for (const auto& entry : fs::directory_iterator(kCorpusDir))
    if (entry.is_directory()) folders.push_back(entry.path().filename().string());
  std::sort(folders.begin(), folders.end());
  std::vector<std::string> readers;
  for (const Reader& r : kReaders) readers.push_back(r.name);
  std::sort(readers.begin(), readers.end());
  EXPECT_EQ(folders, readers);
}

TEST(FuzzCorpusFolders, TargetsRejectWhatTheyCannotRead) {
  const std::string text = "not a mesh";
  const auto* data = reinterpret_cast<const std::uint8_t*>(text.data());
  for (const Reader& r : kReaders) {
    SCOPED_TRACE(r.name);
    EXPECT_EQ(r.run(data, text.size()), Outcome::rejected);
    EXPECT_EQ(r.run(nullptr, 0), Outcome::rejected);
  }
}

INSTANTIATE_TEST_SUITE_P(Readers, FuzzCorpus, ::testing::ValuesIn(kReaders),
                         [](const ::testing::TestParamInfo<Reader>& info) { return std::string(info.param.name); });

}  // namespace
