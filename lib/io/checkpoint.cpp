#include <bbfem/io/checkpoint.hpp>

#include <bbfem/util/error.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace bbfem {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'B', 'B', 'F', 'E', 'M', 'C', 'K', 'P'};
constexpr std::size_t kHeaderSize = 8 + 4 + 4 + 8 + 8;

class Writer {
 public:
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const char*>(p);
    out_.insert(out_.end(), c, c + n);
  }
  void u64(std::uint64_t x) { bytes(&x, sizeof x); }
  void f64(double x) { bytes(&x, sizeof x); }
  void string(const std::string& s) {
    u64(s.size());
    bytes(s.data(), s.size());
  }
  void reals(const double* p, std::size_t n) {
    u64(n);
    bytes(p, n * sizeof(double));
  }
  const std::string& data() const { return out_; }

 private:
  std::string out_;
};

/// Reads the payload; every read past the end is a malformed file.
class Reader {
 public:
  Reader(const std::string& data, std::size_t pos, const std::string& path) : data_(data), pos_(pos), path_(path) {}
  void bytes(void* p, std::size_t n) {
    if (n > data_.size() - pos_) fail();
    if (n == 0) return;  // p may be an empty vector's null data(): memcpy must not see it
    std::memcpy(p, data_.data() + pos_, n);
    pos_ += n;
  }
  std::uint64_t u64() {
    std::uint64_t x;
    bytes(&x, sizeof x);
    return x;
  }
  double f64() {
    double x;
    bytes(&x, sizeof x);
    return x;
  }
  std::size_t count(std::size_t item_size) {
    const std::uint64_t n = u64();
    if (n > (data_.size() - pos_) / item_size) fail();
    return static_cast<std::size_t>(n);
  }
  std::string string() {
    std::string s(count(1), '\0');
    bytes(s.data(), s.size());
    return s;
  }
  std::vector<double> reals() {
    std::vector<double> x(count(sizeof(double)));
    bytes(x.data(), x.size() * sizeof(double));
    return x;
  }
  Eigen::VectorXd vector() {
    const std::vector<double> x = reals();
    return Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
  }
  bool at_end() const { return pos_ == data_.size(); }
  [[noreturn]] void fail() const { throw InputError(path_ + ": malformed checkpoint payload", path_); }

 private:
  const std::string& data_;
  std::size_t pos_;
  const std::string& path_;
};

std::string errno_text() { return std::strerror(errno); }

/// write(2) all of data to fd.
bool write_all(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

}  // namespace

std::uint64_t mesh_fingerprint(const TetMesh& mesh) {
  const std::uint64_t counts[2] = {mesh.vertices.size(), mesh.tets.size()};
  std::uint64_t h = fnv1a64(counts, sizeof counts);
  for (const Vec3& x : mesh.vertices) h = fnv1a64(x.data(), 3 * sizeof(double), h);
  for (const Tet& t : mesh.tets) h = fnv1a64(t.data(), 4 * sizeof(int), h);
  return h;
}

void write_checkpoint(const std::string& path, const Checkpoint& c) {
  if (c.u.size() != c.v.size())
    throw Error(path + ": checkpoint with " + std::to_string(c.u.size()) + " displacements and " +
                std::to_string(c.v.size()) + " velocities");
  Writer p;
  p.u64(c.scene_fingerprint);
  p.u64(c.mesh_fingerprint);
  p.f64(c.t);
  p.reals(c.u.data(), c.u.size());
  p.reals(c.v.data(), c.v.size());
  p.reals(c.private_state.data(), c.private_state.size());
  p.u64(c.integers.size());
  for (const auto& [k, x] : c.integers) {
    p.string(k);
    p.u64(static_cast<std::uint64_t>(x));
  }
  p.u64(c.reals.size());
  for (const auto& [k, x] : c.reals) {
    p.string(k);
    p.f64(x);
  }
  p.u64(c.texts.size());
  for (const auto& [k, x] : c.texts) {
    p.string(k);
    p.string(x);
  }
  p.u64(c.vectors.size());
  for (const auto& [k, x] : c.vectors) {
    p.string(k);
    p.reals(x.data(), x.size());
  }
  Writer file;
  file.bytes(kMagic, sizeof kMagic);
  const std::uint32_t header[2] = {kCheckpointVersion, 0};
  file.bytes(header, sizeof header);
  file.u64(p.data().size());
  file.u64(fnv1a64(p.data().data(), p.data().size()));
  file.bytes(p.data().data(), p.data().size());

  // Temporary, fsync, rename, fsync the folder (POSIX: the rename is atomic
  // within one file system, and durable once the folder is synced).
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(path + ": cannot create the checkpoint (temporary " + tmp + "): " + errno_text());
  const bool ok = write_all(fd, file.data().data(), file.data().size()) && ::fsync(fd) == 0;
  const std::string why = ok ? "" : errno_text();
  if (::close(fd) != 0 || !ok) {
    ::unlink(tmp.c_str());
    throw Error(path + ": writing the checkpoint failed: " + (ok ? errno_text() : why));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string e = errno_text();
    ::unlink(tmp.c_str());
    throw Error(path + ": cannot rename " + tmp + " onto it: " + e);
  }
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);  // best effort: some file systems refuse fsync on folders
    ::close(dfd);
  }
}

Checkpoint read_checkpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open()) throw InputError(path + ": cannot open the checkpoint", path);
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path + ": cannot read the checkpoint", path);
  if (data.size() < kHeaderSize)
    throw InputError(path + ": truncated checkpoint (" + std::to_string(data.size()) + " bytes, shorter than its " +
                         std::to_string(kHeaderSize) + "-byte header)",
                     path);
  if (std::memcmp(data.data(), kMagic, sizeof kMagic) != 0)
    throw InputError(path + ": not a bbfem checkpoint (bad magic)", path);
  std::uint32_t version;
  std::memcpy(&version, data.data() + 8, sizeof version);
  if (version != kCheckpointVersion)
    throw InputError(path + ": checkpoint format version " + std::to_string(version) + ", this bbfem reads version " +
                         std::to_string(kCheckpointVersion),
                     path);
  std::uint64_t size, checksum;
  std::memcpy(&size, data.data() + 16, sizeof size);
  std::memcpy(&checksum, data.data() + 24, sizeof checksum);
  if (size != data.size() - kHeaderSize)
    throw InputError(path + ": truncated checkpoint (payload of " + std::to_string(data.size() - kHeaderSize) +
                         " bytes, the header says " + std::to_string(size) + ")",
                     path);
  if (fnv1a64(data.data() + kHeaderSize, size) != checksum)
    throw InputError(path + ": checkpoint checksum mismatch (the file is corrupted)", path);

  Reader r(data, kHeaderSize, path);
  Checkpoint c;
  c.scene_fingerprint = r.u64();
  c.mesh_fingerprint = r.u64();
  c.t = r.f64();
  c.u = r.vector();
  c.v = r.vector();
  c.private_state = r.vector();
  if (c.u.size() != c.v.size()) r.fail();
  for (std::size_t n = r.count(8); n > 0; --n) {
    std::string k = r.string();
    c.integers[k] = static_cast<std::int64_t>(r.u64());
  }
  for (std::size_t n = r.count(8); n > 0; --n) {
    std::string k = r.string();
    c.reals[k] = r.f64();
  }
  for (std::size_t n = r.count(8); n > 0; --n) {
    std::string k = r.string();
    c.texts[k] = r.string();
  }
  for (std::size_t n = r.count(8); n > 0; --n) {
    std::string k = r.string();
    c.vectors[k] = r.reals();
  }
  if (!r.at_end()) r.fail();
  return c;
}

}  // namespace bbfem
