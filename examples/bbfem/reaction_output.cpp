#include "reaction_output.hpp"

#include <limits>

namespace bbfem::cli {

Eigen::VectorXd full_external_load(const Problem& p, double /*t: the loads are constant in time*/, double scale) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(p.model->space.num_control_points()));
  if (p.gravity_force.size()) f += scale * p.gravity_force;
  if (p.traction_force.size()) f += scale * p.traction_force;
  return f;
}

ReactionOutput::ReactionOutput(const Problem& problem, const MechanicalSystem& system)
    : problem_(problem), reactions_(system, problem.scene.fixed) {}

std::vector<Eigen::Vector3d> ReactionOutput::dynamic(double t, const Eigen::VectorXd& u_full,
                                                     const Eigen::VectorXd& v_full) {
  if (reactions_.num_entries() == 0) return {};
  // A state that stopped being finite (the divergence check then ends the
  // run) has no reactions: NaN rows, no solve on it.
  if (!u_full.allFinite() || !v_full.allFinite())
    return std::vector<Eigen::Vector3d>(reactions_.num_entries(),
                                        Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  const Eigen::VectorXd f = full_external_load(problem_, t);
  // The clamped entries: the supports' acceleration (at rest: zero).
  Eigen::VectorXd a_full = Eigen::VectorXd::Zero(u_full.size());
  reactions_.free_acceleration(u_full, v_full, a_full, f);
  return reactions_.forces(u_full, v_full, a_full, f);
}

std::vector<Eigen::Vector3d> ReactionOutput::at_rest(double t, const Eigen::VectorXd& u_full,
                                                     double load_factor) const {
  if (reactions_.num_entries() == 0) return {};
  return reactions_.forces(u_full, {}, {}, full_external_load(problem_, t, load_factor));
}

}  // namespace bbfem::cli
