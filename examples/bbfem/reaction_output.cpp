#include "reaction_output.hpp"

#include <limits>

namespace bbfem::cli {

Eigen::VectorXd full_external_load(const Problem& p, double t, double scale) {
  return scale * external_load_full(p, t);
}

ReactionOutput::ReactionOutput(const Problem& problem, const MechanicalSystem& system)
    : problem_(problem), system_(system), reactions_(system, problem.scene.fixed) {}

std::vector<Eigen::Vector3d> ReactionOutput::dynamic(double t, const Eigen::VectorXd& u_full,
                                                     const Eigen::VectorXd& v_full) {
  if (reactions_.num_entries() == 0) return {};
  // A state that stopped being finite (the divergence check then ends the
  // run) has no reactions: NaN rows, no solve on it.
  if (!u_full.allFinite() || !v_full.allFinite())
    return std::vector<Eigen::Vector3d>(reactions_.num_entries(),
                                        Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  const Eigen::VectorXd f = full_external_load(problem_, t);
  // The clamped entries: the supports' acceleration (zero at a fixed clamp;
  // at a kink of a motion, the slope before it, as the recorded velocity).
  Eigen::VectorXd a_full =
      system_.full_acceleration(t, Eigen::VectorXd::Zero(system_.size()), Side::before);
  reactions_.free_acceleration(u_full, v_full, a_full, f);
  return reactions_.forces(u_full, v_full, a_full, f);
}

std::vector<Eigen::Vector3d> ReactionOutput::at_rest(double t, const Eigen::VectorXd& u_full,
                                                     double load_factor) const {
  if (reactions_.num_entries() == 0) return {};
  return reactions_.forces(u_full, {}, {}, full_external_load(problem_, t, load_factor));
}

}  // namespace bbfem::cli
