// lib/io/checkpoint: the binary format round-trips every field bit for bit;
// truncated, bit-flipped, foreign and other-version files are refused with
// the file and the reason; the write leaves no temporary; FNV-1a matches its
// published test vectors; and a state written to a checkpoint and read back
// continues a generalized-alpha run bitwise.
#include "sundials_fixtures.hpp"
#include <bbfem/integrators/generalized_alpha.hpp>
#include <bbfem/io/checkpoint.hpp>
#include <bbfem/mesh/tet_mesh.hpp>
#include <bbfem/util/error.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

namespace bbfem {
namespace {

namespace fs = std::filesystem;
using testing::gravity;
using testing::material;
using testing::wall;

fs::path fresh_dir(const std::string& name) { return bbfem_test::process_dir("bbfem_test_checkpoint_" + name); }

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_bytes(const fs::path& p, const std::string& s) {
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(s.data(), static_cast<std::streamsize>(s.size()));
}

Checkpoint sample() {
  Checkpoint c;
  c.scene_fingerprint = 0x0123456789abcdefULL;
  c.mesh_fingerprint = 0xfedcba9876543210ULL;
  c.t = 0.1 + 0.2;  // not a short decimal: a text format would round it
  c.u = Eigen::VectorXd::LinSpaced(7, -1.0 / 3, 2.0 / 7);
  c.v = Eigen::VectorXd::LinSpaced(7, std::nextafter(1.0, 2.0), -5e-300);
  c.private_state = Eigen::VectorXd::Constant(7, -0.0);
  c.integers["steps"] = 1234567890123LL;
  c.integers["negative"] = -42;
  c.reals["dissipated"] = std::numeric_limits<double>::denorm_min();
  c.texts["method"] = "generalized-alpha";
  c.texts["empty"] = "";
  c.vectors["frame_times"] = {0.0, 0.01, 0.02};
  c.vectors["none"] = {};
  return c;
}

/// The what() of the InputError read_checkpoint throws for path (fails the test when none).
std::string refusal(const fs::path& path) {
  try {
    read_checkpoint(path.string());
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), path.string());
    return e.what();
  }
  ADD_FAILURE() << path << " was accepted";
  return {};
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(Checkpoint, Fnv1a64MatchesThePublishedTestVectors) {
  // Landon Curt Noll's FNV test suite (isthe.com/chongo/tech/comp/fnv): FNV-1a 64.
  EXPECT_EQ(fnv1a64("", 0), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a", 1), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a64("foobar", 6), 0x85944171f73967e8ULL);
  // Continuing from a hash is hashing the concatenation.
  EXPECT_EQ(fnv1a64("bar", 3, fnv1a64("foo", 3)), fnv1a64("foobar", 6));
}

TEST(Checkpoint, RoundTripsEveryFieldBitwise) {
  const fs::path dir = fresh_dir("roundtrip");
  const Checkpoint c = sample();
  const std::string path = (dir / "ckpt-1.bin").string();
  write_checkpoint(path, c);
  const Checkpoint r = read_checkpoint(path);
  EXPECT_EQ(r.scene_fingerprint, c.scene_fingerprint);
  EXPECT_EQ(r.mesh_fingerprint, c.mesh_fingerprint);
  EXPECT_EQ(std::memcmp(&r.t, &c.t, sizeof c.t), 0);
  ASSERT_EQ(r.u.size(), c.u.size());
  ASSERT_EQ(r.v.size(), c.v.size());
  ASSERT_EQ(r.private_state.size(), c.private_state.size());
  EXPECT_EQ(std::memcmp(r.u.data(), c.u.data(), sizeof(double) * c.u.size()), 0);
  EXPECT_EQ(std::memcmp(r.v.data(), c.v.data(), sizeof(double) * c.v.size()), 0);
  EXPECT_EQ(std::memcmp(r.private_state.data(), c.private_state.data(), sizeof(double) * c.u.size()), 0);
  EXPECT_EQ(r.integers, c.integers);
  EXPECT_EQ(r.texts, c.texts);
  EXPECT_EQ(r.vectors, c.vectors);
  EXPECT_EQ(r.reals, c.reals);
  // Written under a temporary name and renamed: only the target is left.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(e.path().filename(), "ckpt-1.bin");
  }
  EXPECT_EQ(files, 1);
  // Overwriting replaces the file whole.
  Checkpoint d = c;
  d.t = 2;
  write_checkpoint(path, d);
  EXPECT_EQ(read_checkpoint(path).t, 2.0);
}

TEST(Checkpoint, RefusesTruncatedCorruptedForeignAndOtherVersionFiles) {
  const fs::path dir = fresh_dir("corrupt");
  const fs::path good = dir / "good.bin";
  write_checkpoint(good.string(), sample());
  const std::string bytes = read_bytes(good);
  ASSERT_GT(bytes.size(), 100u);

  const fs::path p = dir / "bad.bin";
  // Truncated anywhere: in the header and in the payload.
  for (std::size_t keep : {std::size_t(0), std::size_t(10), std::size_t(31), std::size_t(32), bytes.size() / 2,
                           bytes.size() - 1}) {
    write_bytes(p, bytes.substr(0, keep));
    EXPECT_TRUE(has(refusal(p), "truncated checkpoint")) << keep << " bytes: " << refusal(p);
    EXPECT_TRUE(has(refusal(p), p.string()));
  }
  // One bit flipped anywhere in the payload: the checksum.
  for (std::size_t at : {std::size_t(32), std::size_t(40), std::size_t(60), bytes.size() / 2, bytes.size() - 1}) {
    for (int bit : {0, 7}) {
      std::string flipped = bytes;
      flipped[at] = static_cast<char>(flipped[at] ^ (1 << bit));
      write_bytes(p, flipped);
      EXPECT_TRUE(has(refusal(p), "checksum mismatch")) << "byte " << at << " bit " << bit << ": " << refusal(p);
    }
  }
  // A bit flipped in the payload size: truncated (the sizes disagree).
  std::string size_flip = bytes;
  size_flip[16] = static_cast<char>(size_flip[16] ^ 1);
  write_bytes(p, size_flip);
  EXPECT_TRUE(has(refusal(p), "truncated checkpoint")) << refusal(p);
  // Not a checkpoint at all.
  write_bytes(p, "t,probe,ux,uy,uz\n0,tip,0,0,0\n0.01,tip,0,0,0\n");
  EXPECT_TRUE(has(refusal(p), "bad magic")) << refusal(p);
  // Another format version.
  std::string v2 = bytes;
  v2[8] = static_cast<char>(kCheckpointVersion + 1);
  write_bytes(p, v2);
  EXPECT_TRUE(has(refusal(p), "format version " + std::to_string(kCheckpointVersion + 1))) << refusal(p);
  // Missing.
  EXPECT_TRUE(has(refusal(dir / "missing.bin"), "cannot open")) << refusal(dir / "missing.bin");
  // The good file still reads.
  EXPECT_NO_THROW(read_checkpoint(good.string()));
}

TEST(Checkpoint, WritingIntoAMissingFolderFailsNamingTheFile) {
  const fs::path dir = fresh_dir("nofolder");
  const std::string path = (dir / "no" / "ckpt-1.bin").string();
  try {
    write_checkpoint(path, sample());
    ADD_FAILURE() << "written into a missing folder";
  } catch (const Error& e) {
    EXPECT_TRUE(has(e.what(), path)) << e.what();
  }
  EXPECT_FALSE(fs::exists(path));
}

TEST(Checkpoint, MeshFingerprintSeesOneUlpAndOneIndex) {
  const TetMesh a = box_mesh(Vec3(1, 0.2, 0.2), {3, 1, 1});
  const TetMesh b = box_mesh(Vec3(1, 0.2, 0.2), {3, 1, 1});
  EXPECT_EQ(mesh_fingerprint(a), mesh_fingerprint(b));
  TetMesh moved = a;
  moved.vertices[5].x() = std::nextafter(moved.vertices[5].x(), 2.0);
  EXPECT_NE(mesh_fingerprint(moved), mesh_fingerprint(a));
  TetMesh renumbered = a;
  std::swap(renumbered.tets[0][1], renumbered.tets[0][2]);
  EXPECT_NE(mesh_fingerprint(renumbered), mesh_fingerprint(a));
  EXPECT_NE(mesh_fingerprint(box_mesh(Vec3(1, 0.2, 0.2), {4, 1, 1})), mesh_fingerprint(a));
}

TEST(Checkpoint, AStateReadBackContinuesGeneralizedAlphaBitwise) {
  // A corotational bar falling under gravity: 0.2 s in one go, and 0.1 s,
  // a checkpoint file, a new integrator from what it read, 0.1 s more.
  const Model model = make_model(box_mesh(Vec3(1, 0.2, 0.2), {4, 1, 1}), 2,
                                 material(MaterialSpec::Model::corotational, 1e6), {wall()});
  MechanicalSystem system(model, testing::corotational_exact(), gravity(model));
  GeneralizedAlphaOptions o;
  o.dt = 0.01;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.num_free());
  GeneralizedAlpha whole(system, o);
  State a{0.0, zero, zero};
  whole.step_to(a, 0.1);
  Checkpoint c;
  c.mesh_fingerprint = mesh_fingerprint(model.mesh);
  c.t = a.t;
  c.u = a.u;
  c.v = a.v;
  c.private_state = whole.private_state();
  const fs::path dir = fresh_dir("continue");
  write_checkpoint((dir / "ckpt-1.bin").string(), c);
  whole.step_to(a, 0.2);

  const Checkpoint r = read_checkpoint((dir / "ckpt-1.bin").string());
  EXPECT_EQ(r.mesh_fingerprint, mesh_fingerprint(model.mesh));
  GeneralizedAlpha resumed(system, o);
  resumed.restore_private_state(r.private_state);
  State b{r.t, r.u, r.v};
  resumed.step_to(b, 0.2);
  EXPECT_EQ(resumed.summary().steps, 10);
  EXPECT_GT(a.u.norm(), 1e-3);  // it moved
  EXPECT_EQ((a.u - b.u).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((a.v - b.v).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((whole.private_state() - resumed.private_state()).cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
}  // namespace bbfem
