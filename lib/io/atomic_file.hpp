// Crash-safe file output: write to a temporary file in the target's folder,
// then rename it onto the target, so a crash or an exception never leaves a
// half-written file under the final name.
#pragma once

#include <fstream>
#include <ostream>
#include <string>

namespace bbfem {

/// RAII writer of one file. The constructor opens a temporary file next to
/// `path` (same folder, so the final rename is atomic on POSIX file systems)
/// and throws std::runtime_error naming `path` when it cannot be created
/// (e.g. the folder does not exist). Write through stream(), then commit().
/// Destroying the object without a successful commit() removes the
/// temporary, so a thrown exception leaves neither the target nor the
/// temporary behind (an existing target is left untouched).
class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// The stream to write to (binary mode, classic "C" locale).
  std::ostream& stream() { return out_; }

  /// Flushes, checks the stream state, closes and renames the temporary onto
  /// the target (replacing an existing file). Throws std::runtime_error
  /// naming the target on any failure (the temporary is then removed).
  /// Calling it twice is an error.
  void commit();

  const std::string& path() const { return path_; }
  /// The temporary's name: `path` + ".tmp." + a per-process-unique tag.
  const std::string& temporary_path() const { return tmp_path_; }

 private:
  std::string path_;
  std::string tmp_path_;
  std::ofstream out_;
  bool committed_ = false;
  bool failed_ = false;
};

/// Writes `contents` to `path` through an AtomicFile; throws
/// std::runtime_error naming `path` on failure.
void write_file_atomically(const std::string& path, const std::string& contents);

}  // namespace bbfem
