#include "outputs.hpp"

#include <bbfem/io/atomic_file.hpp>
#include <bbfem/util/timer.hpp>
#include <bbfem/io/vtu_writer.hpp>
#include <bbfem/fem/stress.hpp>

#include <Eigen/LU>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace bbfem::cli {

namespace fs = std::filesystem;

namespace {
/// Comma-separated numbers at full precision, so CSVs round-trip doubles.
std::string numbers(std::initializer_list<double> values) {
  std::string out;
  char buf[32];
  for (double v : values) {
    std::snprintf(buf, sizeof buf, "%.17g", v);
    if (!out.empty()) out += ',';
    out += buf;
  }
  return out;
}
}  // namespace

std::vector<CsvSpec> csv_files(bool solver_csv) {
  std::vector<CsvSpec> files = {{"probes.csv", "t,probe,ux,uy,uz\n"},
                                {"energy.csv", "t,kinetic,elastic,gravity,external_work,dissipated,total\n"},
                                {"momentum.csv", "t,px,py,pz,lx,ly,lz\n"},
                                {"reactions.csv", "t,fixed,fx,fy,fz\n"}};
  if (solver_csv)
    files.push_back({"solver.csv", "t,steps,newton_iterations,last_step,svd_fallbacks,inverted,step_cuts,order\n"});
  return files;
}

namespace {

std::string errno_text() { return std::strerror(errno); }

/// write(2) all of data to fd (O_APPEND: at the end).
void write_all(int fd, const std::string& data, const std::string& path) {
  const char* p = data.data();
  std::size_t n = data.size();
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(path + ": cannot append: " + errno_text());
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}

}  // namespace

std::string OutputFolder::check_resumable(const std::string& dir, const Checkpoint& c, bool solver_csv) {
  for (const CsvSpec& f : csv_files(solver_csv)) {
    const std::string path = (fs::path(dir) / f.name).string();
    const auto it = c.integers.find(std::string("bytes.") + f.name);
    if (it == c.integers.end()) return std::string("it records no size of ") + f.name;
    struct stat st;
    if (::stat(path.c_str(), &st) != 0) return path + " is missing";
    if (st.st_size < it->second)
      return path + " has " + std::to_string(st.st_size) + " bytes, fewer than the " + std::to_string(it->second) +
             " the checkpoint recorded";
    char last = 0;
    std::ifstream in(path, std::ios::binary);
    in.seekg(it->second - 1);
    if (it->second < 1 || !in.get(last) || last != '\n')
      return path + ": no whole row ends at the " + std::to_string(it->second) + " bytes the checkpoint recorded";
  }
  return {};
}

OutputFolder::OutputFolder(const std::string& dir, const Problem& problem, bool solver_csv, const Checkpoint* resume)
    : dir_(dir), problem_(problem) {
  std::error_code ec;
  fs::create_directories(problem.scene.output.vtu ? fs::path(dir) / "frames" : fs::path(dir), ec);
  if (ec) throw std::runtime_error(dir + ": cannot create the output folder: " + ec.message());
  for (const CsvSpec& f : csv_files(solver_csv)) {
    Csv c;
    c.name = f.name;
    c.header = f.header;
    files_.push_back(std::move(c));
  }
  for (Csv& f : files_) {
    const std::string path = (fs::path(dir_) / f.name).string();
    f.fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (f.fd < 0) throw std::runtime_error(path + ": cannot open for writing: " + errno_text());
    if (resume) {
      // Cut what was appended after the checkpoint, a partial row included.
      f.bytes = resume->integers.at(std::string("bytes.") + f.name);
      const auto rows = resume->integers.find(std::string("rows.") + f.name);
      f.rows = rows == resume->integers.end() ? 0 : rows->second;
      if (::ftruncate(f.fd, f.bytes) != 0) throw std::runtime_error(path + ": cannot truncate: " + errno_text());
    } else {
      if (::ftruncate(f.fd, 0) != 0) throw std::runtime_error(path + ": cannot truncate: " + errno_text());
      f.pending = f.header;
    }
  }
  if (resume) {
    const auto it = resume->vectors.find("frame_times");
    if (it != resume->vectors.end())
      for (double t : it->second) {
        char name[64];
        std::snprintf(name, sizeof name, "frames/frame_%05zu.vtu", frames_.size());
        frames_.emplace_back(t, name);
      }
  }
}

OutputFolder::~OutputFolder() {
  for (Csv& f : files_)
    if (f.fd >= 0) ::close(f.fd);
}

OutputFolder::Csv* OutputFolder::csv_named(const char* name) {
  for (Csv& f : files_)
    if (std::strcmp(f.name, name) == 0) return &f;
  return nullptr;
}

void OutputFolder::record_solver_row(const std::string& row) {
  Csv* solver = csv_named("solver.csv");
  if (!solver) return;
  solver->pending += row;
  ++solver->rows;
}

void OutputFolder::save(Checkpoint& c) const {
  for (const Csv& f : files_) {
    c.integers[std::string("bytes.") + f.name] = f.bytes + static_cast<long long>(f.pending.size());
    c.integers[std::string("rows.") + f.name] = f.rows;
  }
  std::vector<double> times;
  for (const auto& fr : frames_) times.push_back(fr.first);
  c.vectors["frame_times"] = times;
}

void OutputFolder::sync() {
  flush();
  for (Csv& f : files_)
    if (::fsync(f.fd) != 0)
      throw std::runtime_error((fs::path(dir_) / f.name).string() + ": fsync failed: " + errno_text());
}

void OutputFolder::record(double t, const Eigen::VectorXd& u, const Eigen::VectorXd& v,
                          const EnergyRow& e, const MechanicalSystem::Momentum& m,
                          const std::function<std::vector<Eigen::Vector3d>()>& reaction_forces,
                          const MechanicalSystem& system) {
  Timer timer;
  const Model& model = *problem_.model;
  for (std::size_t k = 0; k < problem_.probes.size(); ++k) {
    const Eigen::Vector3d d = evaluate_field(model, problem_.probes[k], u);
    csv(0).pending += numbers({t}) + ',' + problem_.scene.probes[k].name + ',' + numbers({d.x(), d.y(), d.z()}) + '\n';
    ++csv(0).rows;
  }
  csv(1).pending += numbers({t, e.kinetic, e.elastic, e.gravity, e.external_work, e.dissipated, e.total()}) + '\n';
  ++csv(1).rows;
  csv(2).pending +=
      numbers({t, m.linear.x(), m.linear.y(), m.linear.z(), m.angular.x(), m.angular.y(), m.angular.z()}) + '\n';
  ++csv(2).rows;
  Csv& reaction_rows = *csv_named("reactions.csv");
  const std::vector<Eigen::Vector3d> reactions = reaction_forces();
  for (std::size_t k = 0; k < reactions.size(); ++k) {
    const Eigen::Vector3d& r = reactions[k];
    reaction_rows.pending += numbers({t}) + ',' + std::to_string(k) + ',' + numbers({r.x(), r.y(), r.z()}) + '\n';
    ++reaction_rows.rows;
  }
  if (problem_.scene.output.vtu) {
    char name[64];
    std::snprintf(name, sizeof name, "frames/frame_%05zu.vtu", frames_.size());
    VtuFields fields;
    fields.displacement = u;
    fields.velocity = v;
    const int ne = model.mesh.num_tets();
    fields.det_F.resize(ne);
    fields.inverted.resize(ne);
    for (int el = 0; el < ne; ++el) {
      fields.det_F[el] = corner_deformation_gradient(model, el, u).determinant();
      fields.inverted[el] = fields.det_F[el] <= 0 ? 1 : 0;
    }
    if (u.allFinite()) add_stress_arrays(stress_field(system, u), fields);  // else write_vtu refuses u
    write_vtu((fs::path(dir_) / name).string(), model.space, model.mesh, fields);
    frames_.emplace_back(t, name);
  }
  seconds_ += timer.seconds();
}

void OutputFolder::flush() {
  Timer timer;
  for (Csv& f : files_) {
    if (f.pending.empty()) continue;
    write_all(f.fd, f.pending, (fs::path(dir_) / f.name).string());
    f.bytes += static_cast<long long>(f.pending.size());
    f.pending.clear();
  }
  if (problem_.scene.output.vtu) write_pvd((fs::path(dir_) / "series.pvd").string(), frames_);
  seconds_ += timer.seconds();
}

void OutputFolder::write_stats(const nlohmann::json& stats) {
  write_file_atomically((fs::path(dir_) / "stats.json").string(), stats.dump(2) + "\n");
}

}  // namespace bbfem::cli
