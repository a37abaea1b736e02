#include "reference_cache.hpp"

#include <bbfem/io/atomic_file.hpp>
#include <bbfem/util/fnv1a.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace bbfem::cli {

namespace {

// Version 1: magic, version, key, times, probes, dofs, seconds,
// check_err_probe, check_err_final, two strings (u32 length + bytes),
// probe_u, u_final, checksum. Numbers in the machine's byte order (a file
// from another byte order fails the magic or the checksum and is recomputed).
constexpr char kMagic[8] = {'B', 'B', 'F', 'E', 'M', 'R', 'E', 'F'};
constexpr std::uint32_t kVersion = 1;

class Writer {
 public:
  template <class T>
  void put(const T& x) { bytes.append(reinterpret_cast<const char*>(&x), sizeof x); }
  void put_string(const std::string& s) {
    put(static_cast<std::uint32_t>(s.size()));
    bytes += s;
  }
  void put_doubles(const double* x, std::size_t n) { bytes.append(reinterpret_cast<const char*>(x), n * sizeof(double)); }
  std::string bytes;
};

class Parser {
 public:
  explicit Parser(const std::string& b) : bytes_(b) {}
  template <class T>
  bool get(T& x) {
    if (pos_ + sizeof x > bytes_.size()) return false;
    std::memcpy(&x, bytes_.data() + pos_, sizeof x);
    pos_ += sizeof x;
    return true;
  }
  bool get_string(std::string& s) {
    std::uint32_t n = 0;
    if (!get(n) || pos_ + n > bytes_.size()) return false;
    s.assign(bytes_, pos_, n);
    pos_ += n;
    return true;
  }
  bool get_doubles(double* x, std::size_t n) {
    if (n > (bytes_.size() - pos_) / sizeof(double)) return false;
    std::memcpy(x, bytes_.data() + pos_, n * sizeof(double));
    pos_ += n * sizeof(double);
    return true;
  }
  std::size_t position() const { return pos_; }

 private:
  const std::string& bytes_;
  std::size_t pos_ = 0;
};

std::string read_bytes(const std::string& path, bool& ok) {
  std::ifstream in(path, std::ios::binary);
  ok = in.is_open();
  std::ostringstream s;
  if (ok) s << in.rdbuf();
  ok = ok && !in.bad();
  return s.str();
}

}  // namespace

std::uint64_t reference_key(const Scene& scene, const std::string& reference_settings) {
  // The parsed values with defaults as well as the JSON as written, so that
  // a default that changes also changes the key.
  std::ostringstream parsed;
  parsed.precision(17);
  const MaterialSpec& m = scene.material;
  parsed << "degree " << scene.degree << " material " << static_cast<int>(m.model) << " " << m.young << " "
         << m.poisson << " " << m.density << " " << static_cast<int>(m.corotation) << " " << m.inversion_threshold
         << " damping " << scene.damping_mass << " " << scene.damping_stiffness << " time " << scene.time.end << " "
         << scene.time.output_every;
  std::string text = "bbfem compare reference v" + std::to_string(kVersion) + "\n" + scene.solution_json + "\n" +
                     parsed.str() + "\n" + reference_settings + "\n";
  if (scene.mesh.kind != MeshSpec::Kind::box) {
    bool ok = false;
    const std::string mesh = read_bytes(scene.mesh.path, ok);
    if (!ok) throw std::runtime_error(scene.mesh.path + ": cannot read the mesh file");
    text += mesh;
  }
  return fnv1a64(text.data(), text.size());
}

std::string reference_cache_dir(const std::string& given) {
  if (!given.empty()) return given;
  const auto env = [](const char* name) {
    const char* v = std::getenv(name);
    return std::string(v ? v : "");
  };
  if (!env("BBFEM_CACHE_DIR").empty()) return env("BBFEM_CACHE_DIR");
  if (!env("XDG_CACHE_HOME").empty()) return env("XDG_CACHE_HOME") + "/bbfem";
  if (!env("HOME").empty()) return env("HOME") + "/.cache/bbfem";
  return "";
}

std::string reference_cache_path(const std::string& dir, std::uint64_t key) {
  char name[64];
  std::snprintf(name, sizeof name, "reference-%016llx.bin", static_cast<unsigned long long>(key));
  return (std::filesystem::path(dir) / name).string();
}

std::optional<Reference> load_reference(const std::string& path, std::uint64_t key, std::ostream& notes) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::nullopt;
  bool ok = false;
  const std::string bytes = read_bytes(path, ok);
  const auto unusable = [&](const std::string& why) {
    notes << "bbfem compare: note: cached reference " << path << " " << why << "; recomputing it\n";
    return std::nullopt;
  };
  if (!ok) return unusable("cannot be read");
  std::uint64_t stored_sum = 0;
  if (bytes.size() < sizeof kMagic + sizeof stored_sum || bytes.compare(0, sizeof kMagic, kMagic, sizeof kMagic) != 0)
    return unusable("is not a bbfem reference file");
  std::memcpy(&stored_sum, bytes.data() + bytes.size() - sizeof stored_sum, sizeof stored_sum);
  if (fnv1a64(bytes.data(), bytes.size() - sizeof stored_sum) != stored_sum) return unusable("fails its checksum (corrupted)");
  Parser in(bytes);
  char magic[8];
  std::uint32_t version = 0, times = 0, probes = 0;
  std::uint64_t stored_key = 0, dofs = 0;
  Reference r;
  in.get(magic);
  if (!in.get(version) || version != kVersion) return unusable("has another format version");
  if (!in.get(stored_key) || stored_key != key) return unusable("belongs to another scene");
  if (!in.get(times) || !in.get(probes) || !in.get(dofs) || !in.get(r.seconds) || !in.get(r.check_err_probe) ||
      !in.get(r.check_err_final) || !in.get_string(r.description) || !in.get_string(r.check_description))
    return unusable("is truncated");
  r.times = static_cast<int>(times);
  r.probes = static_cast<int>(probes);
  const std::size_t n_probe = std::size_t(times) * probes * 3;
  if (n_probe > bytes.size() || dofs > bytes.size()) return unusable("is truncated");
  r.probe_u.resize(n_probe);
  r.u_final.resize(static_cast<Eigen::Index>(dofs));
  if (!in.get_doubles(r.probe_u.data(), n_probe) || !in.get_doubles(r.u_final.data(), dofs) ||
      in.position() + sizeof stored_sum != bytes.size())
    return unusable("is truncated");
  return r;
}

void save_reference(const std::string& path, std::uint64_t key, const Reference& r) {
  Writer w;
  w.bytes.append(kMagic, sizeof kMagic);
  w.put(kVersion);
  w.put(key);
  w.put(static_cast<std::uint32_t>(r.times));
  w.put(static_cast<std::uint32_t>(r.probes));
  w.put(static_cast<std::uint64_t>(r.u_final.size()));
  w.put(r.seconds);
  w.put(r.check_err_probe);
  w.put(r.check_err_final);
  w.put_string(r.description);
  w.put_string(r.check_description);
  w.put_doubles(r.probe_u.data(), r.probe_u.size());
  w.put_doubles(r.u_final.data(), static_cast<std::size_t>(r.u_final.size()));
  w.put(fnv1a64(w.bytes.data(), w.bytes.size()));
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
  if (ec) throw std::runtime_error(path + ": cannot create the cache folder: " + ec.message());
  write_file_atomically(path, w.bytes);
}

}  // namespace bbfem::cli
