// The output folder of a run: probes.csv, energy.csv, momentum.csv,
// frames/*.vtu with series.pvd, and stats.json. Every file is written under a
// temporary name and renamed.
#pragma once

#include <bbfem/fem/mechanical_system.hpp>
#include "scene_setup.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace bbfem::cli {

/// One row of energy.csv. gravity is the potential -f_g . u, external_work
/// the work f_loads . u of the (constant) face loads, dissipated the energy
/// damping took from t = 0, so that total() is conserved by the equations of
/// motion.
struct EnergyRow {
  double t = 0, kinetic = 0, elastic = 0, gravity = 0, external_work = 0, dissipated = 0;
  double total() const { return kinetic + elastic + gravity - external_work + dissipated; }
};

class OutputFolder {
 public:
  /// Creates the folder (and frames/ when frames are asked for).
  OutputFolder(const std::string& dir, const Problem& problem);

  /// Records one output time: probe values, energies, momenta, and a frame
  /// when the scene asks for VTU output. u and v hold 3 entries per control
  /// point.
  void record(double t, const Eigen::VectorXd& u_full, const Eigen::VectorXd& v_full,
              const EnergyRow& energy, const MechanicalSystem::Momentum& momentum);

  /// Writes probes.csv, energy.csv, momentum.csv and series.pvd as recorded
  /// so far, so a long run can be looked at while it goes on.
  void flush();

  void write_stats(const nlohmann::json& stats);

  double seconds() const { return seconds_; }
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  const Problem& problem_;
  std::string probe_rows_, energy_rows_, momentum_rows_;
  std::vector<std::pair<double, std::string>> frames_;
  double seconds_ = 0;
};

}  // namespace bbfem::cli
