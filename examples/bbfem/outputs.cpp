#include "outputs.hpp"

#include <bbfem/io/atomic_file.hpp>
#include <bbfem/util/timer.hpp>
#include <bbfem/io/vtu_writer.hpp>

#include <Eigen/LU>

#include <cstdio>
#include <initializer_list>
#include <filesystem>
#include <stdexcept>

namespace bbfem::cli {

namespace fs = std::filesystem;

namespace {
/// Comma-separated numbers at full precision, so CSVs round-trip doubles.
std::string csv(std::initializer_list<double> values) {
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

OutputFolder::OutputFolder(const std::string& dir, const Problem& problem)
    : dir_(dir), problem_(problem) {
  std::error_code ec;
  fs::create_directories(problem.scene.output.vtu ? fs::path(dir) / "frames" : fs::path(dir), ec);
  if (ec) throw std::runtime_error(dir + ": cannot create the output folder: " + ec.message());
}

void OutputFolder::record(double t, const Eigen::VectorXd& u, const Eigen::VectorXd& v,
                          const EnergyRow& e, const MechanicalSystem::Momentum& m) {
  Timer timer;
  const Model& model = *problem_.model;
  for (std::size_t k = 0; k < problem_.probes.size(); ++k) {
    const Eigen::Vector3d d = evaluate_field(model, problem_.probes[k], u);
    probe_rows_ += csv({t}) + ',' + problem_.scene.probes[k].name + ',' +
                   csv({d.x(), d.y(), d.z()}) + '\n';
  }
  energy_rows_ += csv({t, e.kinetic, e.elastic, e.gravity, e.external_work, e.dissipated, e.total()}) + '\n';
  momentum_rows_ += csv({t, m.linear.x(), m.linear.y(), m.linear.z(), m.angular.x(), m.angular.y(), m.angular.z()}) +
                    '\n';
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
    write_vtu((fs::path(dir_) / name).string(), model.space, model.mesh, fields);
    frames_.emplace_back(t, name);
  }
  seconds_ += timer.seconds();
}

void OutputFolder::flush() {
  Timer timer;
  write_file_atomically((fs::path(dir_) / "probes.csv").string(), "t,probe,ux,uy,uz\n" + probe_rows_);
  write_file_atomically((fs::path(dir_) / "energy.csv").string(),
                        "t,kinetic,elastic,gravity,external_work,dissipated,total\n" + energy_rows_);
  write_file_atomically((fs::path(dir_) / "momentum.csv").string(), "t,px,py,pz,lx,ly,lz\n" + momentum_rows_);
  if (problem_.scene.output.vtu) write_pvd((fs::path(dir_) / "series.pvd").string(), frames_);
  seconds_ += timer.seconds();
}

void OutputFolder::write_stats(const nlohmann::json& stats) {
  write_file_atomically((fs::path(dir_) / "stats.json").string(), stats.dump(2) + "\n");
}

}  // namespace bbfem::cli
