// Runs the bbfem program as a child process (fork + exec) for the CLI tests
// that send it signals or time it: its stdout and stderr go to files in the
// run's folder.
#pragma once

#include "test_support.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

namespace bbfem_test {

struct Result {
  int status = -1;       // exit status, or -signal when a signal ended it
  double seconds = 0;    // wall time
  std::string err;       // stderr
};

/// Runs `bbfem args...` in dir (fork + exec); when kill_after > 0, sends
/// `signals` (one after the other, at once) after that many seconds.
inline Result bbfem(const std::filesystem::path& dir, const std::vector<std::string>& args, double kill_after = 0,
             const std::vector<int>& signals = {SIGTERM}) {
  const std::string err_path = (dir / "stderr.txt").string();
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    if (chdir(dir.c_str()) != 0) _exit(127);
    const int out = open("stdout.txt", O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = open("stderr.txt", O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(out, 1);
    dup2(err, 2);
    std::vector<std::string> all = {BBFEM_BIN_DIR "/bbfem"};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  Result r;
  if (pid < 0) return r;
  if (kill_after > 0) {
    // The delay counts from the moment the run has opened its outputs (its
    // signal handlers are installed before that), so that a loaded machine
    // does not turn the test into one of process start-up.
    const auto out = std::find(args.begin(), args.end(), std::string("--out"));
    if (out != args.end() && out + 1 != args.end()) {
      const std::filesystem::path energy = dir / *(out + 1) / "energy.csv";
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
      while (!std::filesystem::exists(energy) && std::chrono::steady_clock::now() < give_up)
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(kill_after));
    for (int signo : signals) kill(pid, signo);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  r.err = slurp(err_path);
  return r;
}

}  // namespace bbfem_test
