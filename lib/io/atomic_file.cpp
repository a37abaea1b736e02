#include <bbfem/io/atomic_file.hpp>
#include <bbfem/util/error.hpp>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <locale>
#include <random>
#include <stdexcept>
#include <system_error>

namespace bbfem {

namespace fs = std::filesystem;

namespace {

/// A tag unique to this process (random, drawn once) and this object
/// (a counter), so concurrent writers of the same target never share a
/// temporary.
std::string unique_tag() {
  static const unsigned long long process_tag = [] {
    std::random_device rd;
    const auto now = static_cast<unsigned long long>(
        std::chrono::steady_clock::now().time_since_epoch().count());
    return (static_cast<unsigned long long>(rd()) << 32 ^ rd()) ^ now;
  }();
  static std::atomic<unsigned long long> counter{0};
  char buf[48];
  std::snprintf(buf, sizeof buf, "%08llx-%llu", process_tag & 0xffffffffULL, counter++);
  return buf;
}

std::string errno_text() {
  const int err = errno;
  return err ? std::string(": ") + std::strerror(err) : std::string();
}

}  // namespace

AtomicFile::AtomicFile(const std::string& path)
    : path_(path), tmp_path_(path + ".tmp." + unique_tag()) {
  if (path.empty()) throw Error("AtomicFile: empty output path");
  errno = 0;
  out_.open(tmp_path_, std::ios::out | std::ios::binary | std::ios::trunc);
  if (!out_.is_open())
    throw Error(path_ + ": cannot create the file (temporary " + tmp_path_ + ")" +
                             errno_text());
  out_.imbue(std::locale::classic());
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  if (out_.is_open()) out_.close();
  std::error_code ec;
  fs::remove(tmp_path_, ec);  // never throws from a destructor
}

void AtomicFile::commit() {
  if (committed_) throw Error(path_ + ": AtomicFile committed twice");
  if (failed_) throw Error(path_ + ": AtomicFile commit after a failed commit");
  const auto fail = [this](const std::string& what) {
    failed_ = true;
    if (out_.is_open()) out_.close();
    std::error_code ec;
    fs::remove(tmp_path_, ec);
    throw Error(path_ + ": " + what);
  };
  errno = 0;
  out_.flush();
  if (!out_) fail("write failed" + errno_text());
  out_.close();
  if (out_.fail()) fail("closing the temporary failed" + errno_text());
  std::error_code ec;
  fs::rename(tmp_path_, path_, ec);
  if (ec) fail("cannot rename " + tmp_path_ + " onto it: " + ec.message());
  committed_ = true;
}

void write_file_atomically(const std::string& path, const std::string& contents) {
  AtomicFile file(path);
  file.stream().write(contents.data(), static_cast<std::streamsize>(contents.size()));
  file.commit();
}

}  // namespace bbfem
