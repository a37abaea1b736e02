// Long runs: checkpoints every T simulated seconds, resume from the newest
// valid checkpoint, and SIGINT / SIGTERM turned into a clean stop.
//
// The checkpoints of DIR are DIR/checkpoints/ckpt-<n>.bin (n = 1, 2, ...;
// the last kKeptCheckpoints are kept), written by run_dynamic at output
// times (and where a signal stopped a fixed-step run), so that a resume
// continues exactly after the last output row written.
//
// Signals: the handler only sets a flag (a volatile std::sig_atomic_t, the
// one thing a handler may portably do); run_dynamic checks it after every
// step of a fixed-step scheme and every output time of IDA and ARKODE,
// flushes, writes a checkpoint and exits with kInterruptedStatus. A second signal before that ends the process at once
// (the default action, re-raised from the handler: signal() and raise() are
// async-signal-safe).
#pragma once

#include <bbfem/io/checkpoint.hpp>

#include <cstdint>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace bbfem::cli {

/// The exit status of a run stopped by SIGINT or SIGTERM after it wrote its
/// checkpoint (1 stays "failed", 0 "completed").
constexpr int kInterruptedStatus = 3;
constexpr int kKeptCheckpoints = 3;

/// What `bbfem run` was asked for beyond the scene.
struct RunControl {
  double checkpoint_every = 0;  // simulated seconds; 0: no periodic checkpoints
  bool resume = false;          // continue from the newest valid checkpoint in the output folder
};

/// Installs the SIGINT / SIGTERM handlers.
void install_interrupt_handlers();
/// The signal that asked the run to stop, 0 when none did.
int interrupt_signal();
/// "SIGINT", "SIGTERM" or "signal N".
std::string signal_name(int signo);

/// DIR/checkpoints/ckpt-<n>.bin.
std::string checkpoint_path(const std::string& out_dir, long n);
/// The checkpoints in DIR/checkpoints as (n, path), newest (largest n) first.
std::vector<std::pair<long, std::string>> list_checkpoints(const std::string& out_dir);
/// Removes all but the newest `keep` checkpoints.
void prune_checkpoints(const std::string& out_dir, int keep = kKeptCheckpoints);
/// Removes every checkpoint (a fresh run in a folder used before).
void remove_checkpoints(const std::string& out_dir);

/// The newest checkpoint in DIR that reads back whole (magic, version,
/// size, checksum), belongs to this scene and mesh, and whose CSV sizes the
/// folder's files can be cut back to (accept returns an empty string for
/// that, or the reason). Each refused checkpoint is reported on `log` with
/// its file and reason. Throws InputError naming the folder when none is
/// valid (nothing is changed then). `path` receives the file used.
Checkpoint newest_valid_checkpoint(const std::string& out_dir, std::uint64_t scene_fingerprint,
                                   std::uint64_t mesh_fingerprint,
                                   const std::function<std::string(const Checkpoint&)>& accept, std::ostream& log,
                                   std::string& path);

}  // namespace bbfem::cli
