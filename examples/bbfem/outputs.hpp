// The output folder of a run: probes.csv, energy.csv, momentum.csv,
// reactions.csv, solver.csv (time-dependent runs), frames/*.vtu with
// series.pvd (stress, von Mises and principal strains included), and
// stats.json.
//
// The CSV files grow by appending: flush() writes the rows recorded since
// the last flush with one write(2) per file (opened with O_APPEND), so a
// file only ever grows by whole rows unless the process dies inside that
// write; then a trailing partial row is left, which a resume cuts off
// (it truncates every CSV to the size its checkpoint recorded). The VTU
// frames and series.pvd (small: one line per frame) are written under a
// temporary name and renamed, the .pvd again at every flush, so it is always
// a valid collection of whole frames. stats.json is written the same way.
#pragma once

#include <bbfem/fem/mechanical_system.hpp>
#include "scene_setup.hpp"

#include <bbfem/io/checkpoint.hpp>

#include <nlohmann/json.hpp>

#include <functional>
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
  /// Creates the folder (and frames/ when frames are asked for). Without
  /// `resume`, starts every CSV afresh with its header line (solver.csv only
  /// when `solver_csv`); with it, truncates each CSV to the size the
  /// checkpoint recorded (check_resumable must have accepted it) and
  /// continues the frames and series.pvd after its frames.
  OutputFolder(const std::string& dir, const Problem& problem, bool solver_csv = false,
               const Checkpoint* resume = nullptr);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  /// Records one output time: probe values, energies, momenta, the
  /// reactions (one row per fixed entry, evaluated here so that their time
  /// counts as output), and a frame when the scene asks for VTU output
  /// (with the stress field of `system`'s material). u and v hold 3
  /// entries per control point.
  void record(double t, const Eigen::VectorXd& u_full, const Eigen::VectorXd& v_full,
              const EnergyRow& energy, const MechanicalSystem::Momentum& momentum,
              const std::function<std::vector<Eigen::Vector3d>()>& reactions, const MechanicalSystem& system);
  /// Records one row of solver.csv (with its newline).
  void record_solver_row(const std::string& row);

  /// Appends the rows recorded since the last flush to the CSVs and writes
  /// series.pvd, so a long run can be looked at while it goes on.
  void flush();
  /// flush(), then fsync of every CSV, so that the sizes save() records are
  /// on disk before a checkpoint refers to them.
  void sync();

  /// The bookkeeping a checkpoint keeps (after sync()): the size of each
  /// CSV ("bytes.<file>"), its row count ("rows.<file>") and the frames'
  /// times ("frame_times").
  void save(Checkpoint& c) const;
  /// Empty when the files in `dir` can continue from c: each CSV at least
  /// as long as recorded, with a whole row ending there; otherwise the
  /// reason, naming the file.
  static std::string check_resumable(const std::string& dir, const Checkpoint& c, bool solver_csv);

  void write_stats(const nlohmann::json& stats);

  double seconds() const { return seconds_; }
  const std::string& dir() const { return dir_; }

 private:
  struct Csv {
    const char* name = nullptr;
    const char* header = nullptr;
    int fd = -1;
    std::string pending;  // recorded, not yet written
    long long bytes = 0;  // written so far
    long long rows = 0;   // data rows written or pending
  };
  Csv& csv(int k) { return files_[k]; }
  Csv* csv_named(const char* name);

  std::string dir_;
  const Problem& problem_;
  std::vector<Csv> files_;  // probes, energy, momentum, reactions[, solver]
  std::vector<std::pair<double, std::string>> frames_;
  double seconds_ = 0;
};

/// The CSV files of a run, with their headers, in OutputFolder's order.
struct CsvSpec {
  const char* name;
  const char* header;
};
std::vector<CsvSpec> csv_files(bool solver_csv);

}  // namespace bbfem::cli
