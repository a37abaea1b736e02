// Reaction forces at the clamped regions: what the supports exert on the
// body to hold its clamped DOFs. Over ALL DOFs (3 per control point, clamped
// ones included) the equations of motion with the support force R read
//   M a + D(u) v + f(u) = f_ext + R,
// R zero on the free DOFs, so on the clamped ones
//   R = f(u) + M a + D(u) v - f_ext
// (internal force minus external, inertial -M a and damping -D v forces).
// Summed over the clamped DOFs of each `fixed` entry it is the resultant
// force the support exerts on the body (the body pushes on the support with
// -R). A static cantilever's reactions therefore balance its load,
// sum R + sum f_ext = 0, and a hanging bar's reaction is its weight
// pointing up.
//
// A clamped DOF belongs to the first entry whose box holds its control
// point and which clamps that component, so a control point in two boxes
// is counted once.
//
// Every vector here is full length; the clamped entries of u, v and a carry
// the motion of the supports (zero for a support at rest), the free
// accelerations come from the equations of motion (free_acceleration) when
// the integrator's state has none.
#pragma once

#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/fem/model_spec.hpp>
#include <bbfem/linalg/linear_solver.hpp>

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace bbfem {

class ReactionForces {
 public:
  /// `fixed`: the clamps the system's model was built with, in order.
  /// Keeps a reference to the system (it must outlive this object).
  ReactionForces(const MechanicalSystem& system, const std::vector<FixedSpec>& fixed);
  ~ReactionForces();
  ReactionForces(const ReactionForces&) = delete;
  ReactionForces& operator=(const ReactionForces&) = delete;

  int num_entries() const { return static_cast<int>(entry_dofs_.size()); }
  /// The fixed entry each DOF reports to (-1: free, or clamped by no entry).
  const std::vector<int>& entry_of_dof() const { return entry_of_dof_; }

  /// R summed per fixed entry from the full-length u, v, a and f_ext (an
  /// empty v or a counts as zero: the static reaction f(u) - f_ext).
  /// Evaluates only the elements that hold a clamped DOF.
  std::vector<Eigen::Vector3d> forces(const Eigen::VectorXd& u_full, const Eigen::VectorXd& v_full,
                                      const Eigen::VectorXd& a_full, const Eigen::VectorXd& f_ext_full) const;

  /// Sets the free entries of a_full to the acceleration of the equations
  /// of motion, M_ff a_f = -(f(u) + M a + D v - f_ext)_f evaluated with the
  /// clamped accelerations a_full holds and a_f = 0. M_ff (system.mass())
  /// is factored on the first call, by `mass_solver` (only the first
  /// call's is used; null: the automatic choice, KLU or CHOLMOD by size).
  /// A linear material's free rows come from the assembled K, M and D
  /// (plus what the clamped entries give through the support elements), a
  /// corotational one's from one loop over every element.
  void free_acceleration(const Eigen::VectorXd& u_full, const Eigen::VectorXd& v_full, Eigen::VectorXd& a_full,
                         const Eigen::VectorXd& f_ext_full, std::unique_ptr<LinearSolver> mass_solver = nullptr);

  /// r = f(u) + M a + D v - f_ext over all DOFs, from the given elements.
  Eigen::VectorXd residual(const std::vector<int>& elements, const Eigen::VectorXd& u_full,
                           const Eigen::VectorXd& v_full, const Eigen::VectorXd& a_full,
                           const Eigen::VectorXd& f_ext_full) const;

 private:
  const MechanicalSystem& system_;
  std::vector<int> entry_of_dof_;
  std::vector<std::vector<int>> entry_dofs_;  // per entry, its clamped DOFs
  std::vector<int> support_elements_;         // elements holding a clamped DOF
  std::vector<int> all_elements_;
  std::unique_ptr<LinearSolver> mass_solver_;
};

}  // namespace bbfem
