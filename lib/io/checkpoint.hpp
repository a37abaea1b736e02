// Checkpoints of a time-dependent run: everything needed to continue it
// bitwise (a fixed-step method) or from the same state (an adaptive one),
// in one versioned binary file with a checksum.
//
//   Checkpoint c;
//   c.t = state.t; c.u = state.u; c.v = state.v;
//   c.private_state = integrator.private_state();
//   c.integers["steps"] = integrator.summary().steps;
//   write_checkpoint("out/checkpoints/ckpt-3.bin", c);
//   Checkpoint back = read_checkpoint("out/checkpoints/ckpt-3.bin");
//
// The file (all numbers in the writer's byte order, little-endian on every
// machine bbfem builds on; a reader of the other order sees a bad magic):
//   magic  "BBFEMCKP" (8 bytes)
//   u32    format version (kCheckpointVersion)
//   u32    0 (reserved)
//   u64    payload size in bytes
//   u64    FNV-1a 64 of the payload
//   payload: u64 scene fingerprint, u64 mesh fingerprint, f64 t,
//            vectors u, v, private_state (u64 count + f64 each),
//            then the integer, real, text and real-vector maps (u64 count,
//            then per entry a string key (u64 length + bytes) and its value).
// FNV-1a 64 (util/fnv1a.hpp) catches a truncated or bit-flipped file.
//
// Writing is atomic and durable: a temporary name in the same folder,
// fsync, rename onto the target, fsync of the folder, so that after a crash
// the target is either the old file or the whole new one.
#pragma once

#include <bbfem/mesh/tet_mesh.hpp>
#include <bbfem/util/fnv1a.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace bbfem {

constexpr std::uint32_t kCheckpointVersion = 1;

struct Checkpoint {
  std::uint64_t scene_fingerprint = 0;  // what the state belongs to (see scene_fingerprint)
  std::uint64_t mesh_fingerprint = 0;   // mesh_fingerprint() of the run's mesh
  double t = 0;
  Eigen::VectorXd u, v;                 // the state over the free DOFs
  Eigen::VectorXd private_state;        // TimeIntegrator::private_state()
  /// Named values a caller keeps with the state: counters, output
  /// bookkeeping, settings (the CLI's names are documented in the README).
  std::map<std::string, std::int64_t> integers;
  std::map<std::string, double> reals;
  std::map<std::string, std::string> texts;
  std::map<std::string, std::vector<double>> vectors;
};

/// FNV-1a 64 of the vertex coordinates (as stored doubles) and the tets'
/// vertex indices, with their counts: equal for the same mesh read twice.
std::uint64_t mesh_fingerprint(const TetMesh& mesh);

/// Writes c to `path` atomically and durably (see the file comment). Throws
/// std::runtime_error (Error) naming `path` on any I/O failure; the target
/// is then left as it was.
void write_checkpoint(const std::string& path, const Checkpoint& c);

/// Reads a checkpoint. Throws InputError naming `path` and what is wrong:
/// cannot open, too short / truncated, bad magic, version other than
/// kCheckpointVersion, checksum mismatch, malformed payload.
Checkpoint read_checkpoint(const std::string& path);

}  // namespace bbfem
