#include "run_control.hpp"

#include <bbfem/util/error.hpp>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <functional>

namespace bbfem::cli {

namespace fs = std::filesystem;

namespace {

volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_interrupt(int signo) {
  if (g_signal != 0) {  // the second one: stop now
    std::signal(signo, SIG_DFL);
    std::raise(signo);
    return;
  }
  g_signal = signo;
}

}  // namespace

void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // a write(2) under way finishes instead of failing with EINTR
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int interrupt_signal() { return g_signal; }

std::string signal_name(int signo) {
  if (signo == SIGINT) return "SIGINT";
  if (signo == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(signo);
}

std::string checkpoint_path(const std::string& out_dir, long n) {
  return (fs::path(out_dir) / "checkpoints" / ("ckpt-" + std::to_string(n) + ".bin")).string();
}

std::vector<std::pair<long, std::string>> list_checkpoints(const std::string& out_dir) {
  std::vector<std::pair<long, std::string>> found;
  std::error_code ec;
  for (fs::directory_iterator it(fs::path(out_dir) / "checkpoints", ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    long n = 0;
    char tail = 0;
    // ckpt-<n>.bin exactly (not the temporaries ckpt-<n>.bin.tmp.<pid>).
    if (std::sscanf(name.c_str(), "ckpt-%ld.bi%c", &n, &tail) == 2 && tail == 'n' &&
        name == "ckpt-" + std::to_string(n) + ".bin")
      found.emplace_back(n, it->path().string());
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  return found;
}

void prune_checkpoints(const std::string& out_dir, int keep) {
  const auto found = list_checkpoints(out_dir);
  std::error_code ec;
  for (std::size_t k = static_cast<std::size_t>(keep); k < found.size(); ++k) fs::remove(found[k].second, ec);
  // Temporaries a killed writer left (this process renames its own before it prunes).
  std::vector<fs::path> stale;
  for (fs::directory_iterator it(fs::path(out_dir) / "checkpoints", ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind("ckpt-", 0) == 0 && name.find(".bin.tmp.") != std::string::npos) stale.push_back(it->path());
  }
  for (const fs::path& p : stale) fs::remove(p, ec);
}

void remove_checkpoints(const std::string& out_dir) { prune_checkpoints(out_dir, 0); }

Checkpoint newest_valid_checkpoint(const std::string& out_dir, std::uint64_t scene_fingerprint,
                                   std::uint64_t mesh_fingerprint,
                                   const std::function<std::string(const Checkpoint&)>& accept, std::ostream& log,
                                   std::string& path) {
  const auto found = list_checkpoints(out_dir);
  const std::string folder = (fs::path(out_dir) / "checkpoints").string();
  if (found.empty()) throw InputError(folder + ": no checkpoint to resume from", folder);
  for (const auto& [n, file] : found) {
    std::string reason;
    Checkpoint c;
    try {
      c = read_checkpoint(file);
      if (c.scene_fingerprint != scene_fingerprint)
        reason = file + ": the checkpoint belongs to another scene (its fingerprint differs)";
      else if (c.mesh_fingerprint != mesh_fingerprint)
        reason = file + ": the checkpoint belongs to another mesh (its fingerprint differs)";
      else if (std::string r = accept(c); !r.empty())
        reason = file + ": " + r;
    } catch (const InputError& e) {
      reason = e.what();
    }
    if (reason.empty()) {
      path = file;
      return c;
    }
    log << "bbfem: refusing checkpoint " << reason << "\n";
  }
  throw InputError(folder + ": no valid checkpoint to resume from (" + std::to_string(found.size()) +
                       " refused, see above); nothing was changed",
                   folder);
}

}  // namespace bbfem::cli
