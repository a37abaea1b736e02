// The reactions a run writes to reactions.csv: per `fixed` entry of the
// scene, the force its support exerts on the body (lib/fem/reactions.hpp),
// at every output time of a dynamic run (free accelerations from the
// equations of motion at the recorded state) and once for a static run.
#pragma once

#include <bbfem/fem/reactions.hpp>
#include "scene_setup.hpp"

#include <Eigen/Core>

#include <vector>

namespace bbfem::cli {

/// The external load over ALL DOFs at time t (gravity and face loads, with
/// their time functions), `scale` times.
Eigen::VectorXd full_external_load(const Problem& problem, double t, double scale = 1.0);

class ReactionOutput {
 public:
  /// Keeps references to both (they must outlive this object).
  ReactionOutput(const Problem& problem, const MechanicalSystem& system);
  /// At an output time of a dynamic run, from the full-length u and v.
  std::vector<Eigen::Vector3d> dynamic(double t, const Eigen::VectorXd& u_full, const Eigen::VectorXd& v_full);
  /// At a static equilibrium under load_factor times the loads at time t.
  std::vector<Eigen::Vector3d> at_rest(double t, const Eigen::VectorXd& u_full, double load_factor) const;

 private:
  const Problem& problem_;
  const MechanicalSystem& system_;
  ReactionForces reactions_;
};

}  // namespace bbfem::cli
