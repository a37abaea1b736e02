// Reaction forces; see reactions.hpp.
//
// Tests (tests/test_stress.cpp): a static cantilever's reactions balance its
// load to round-off, a hanging bar's reaction is its weight rho g V, and a
// suddenly loaded bar's support force grows as rho g A c t (the 1-D wave
// solution) while matching the rate of change of the momentum.
#include <bbfem/fem/reactions.hpp>

#include <bbfem/fem/degree.hpp>
#include <bbfem/linalg/solver_choice.hpp>
#include <bbfem/util/error.hpp>
#include <bbfem/util/parallel.hpp>

#include <numeric>

namespace bbfem {

ReactionForces::ReactionForces(const MechanicalSystem& system, const std::vector<FixedSpec>& fixed)
    : system_(system) {
  const Model& m = system.model();
  const int ncp = m.space.num_control_points();
  entry_of_dof_.assign(3 * static_cast<std::size_t>(ncp), -1);
  entry_dofs_.resize(fixed.size());
  for (int n = 0; n < ncp; ++n)
    for (int c = 0; c < 3; ++c) {
      const int dof = 3 * n + c;
      if (m.dofs.free_index[dof] >= 0) continue;
      for (std::size_t k = 0; k < fixed.size(); ++k)
        if (fixed[k].components[c] && fixed[k].box.contains(m.space.rest_positions[n])) {
          entry_of_dof_[dof] = static_cast<int>(k);
          entry_dofs_[k].push_back(dof);
          break;
        }
    }
  const int ne = m.mesh.num_tets(), npe = m.space.nodes_per_element;
  for (int e = 0; e < ne; ++e) {
    const int* nodes = m.space.nodes(e);
    bool support = false;
    for (int i = 0; i < npe && !support; ++i)
      for (int c = 0; c < 3; ++c) support = support || entry_of_dof_[3 * nodes[i] + c] >= 0;
    if (support) support_elements_.push_back(e);
  }
  all_elements_.resize(ne);
  std::iota(all_elements_.begin(), all_elements_.end(), 0);
}

ReactionForces::~ReactionForces() = default;

Eigen::VectorXd ReactionForces::residual(const std::vector<int>& elements, const Eigen::VectorXd& u,
                                         const Eigen::VectorXd& v, const Eigen::VectorXd& a,
                                         const Eigen::VectorXd& f_ext) const {
  const Model& m = system_.model();
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(m.space.num_control_points());
  if (u.size() != n || f_ext.size() != n || (v.size() != 0 && v.size() != n) || (a.size() != 0 && a.size() != n))
    throw InputError("ReactionForces: vectors must have 3 entries per control point (" + std::to_string(n) + ")");
  const int npe = m.space.nodes_per_element, count = static_cast<int>(elements.size());
  const bool damped = system_.has_damping() && v.size() != 0;
  std::vector<Eigen::VectorXd> parts(count);
#pragma omp parallel for schedule(static) if (count >= kMinParallelElements)
  for (int q = 0; q < count; ++q) {
    const int e = elements[q];
    Eigen::VectorXd r = system_.element_force(e, u);
    if (damped) r += system_.element_damping_force(e, u, v);
    if (a.size() != 0) {
      const int* nodes = m.space.nodes(e);
      const ElementData& d = m.elements[e];
      with_degree(m.degree(), [&](auto P) {
        const ScalarElementMatrix<decltype(P)::value> Me = mass_matrix<decltype(P)::value>(d.geometry, d.density);
        for (int i = 0; i < npe; ++i)
          for (int j = 0; j < npe; ++j) r.segment<3>(3 * i) += Me(i, j) * a.segment<3>(3 * nodes[j]);
      });
    }
    parts[q] = std::move(r);
  }
  // Summed in element order: the same sums with any thread count.
  Eigen::VectorXd out = -f_ext;
  for (int q = 0; q < count; ++q) {
    const int* nodes = m.space.nodes(elements[q]);
    for (int i = 0; i < npe; ++i) out.segment<3>(3 * nodes[i]) += parts[q].segment<3>(3 * i);
  }
  return out;
}

std::vector<Eigen::Vector3d> ReactionForces::forces(const Eigen::VectorXd& u, const Eigen::VectorXd& v,
                                                    const Eigen::VectorXd& a, const Eigen::VectorXd& f_ext) const {
  const Eigen::VectorXd r = residual(support_elements_, u, v, a, f_ext);
  std::vector<Eigen::Vector3d> out(entry_dofs_.size(), Eigen::Vector3d::Zero());
  for (std::size_t k = 0; k < entry_dofs_.size(); ++k)
    for (int dof : entry_dofs_[k]) out[k][dof % 3] += r[dof];
  return out;
}

void ReactionForces::free_acceleration(const Eigen::VectorXd& u, const Eigen::VectorXd& v, Eigen::VectorXd& a,
                                       const Eigen::VectorXd& f_ext, std::unique_ptr<LinearSolver> mass_solver) {
  const Model& m = system_.model();
  if (a.size() != u.size()) a = Eigen::VectorXd::Zero(u.size());
  for (std::size_t i = 0; i < m.dofs.free_index.size(); ++i)
    if (m.dofs.free_index[i] >= 0) a[i] = 0;
  if (!mass_solver_) {
    mass_solver_ = mass_solver ? std::move(mass_solver)
                               : make_linear_solver(LinearSolverKind::automatic, m.num_free(), true);
    MatrixProperties properties;
    properties.symmetric = true;
    mass_solver_->analyze(system_.mass(), properties);
    mass_solver_->factor(system_.mass());
  }
  Eigen::VectorXd rhs;
  if (system_.is_linear()) {
    // f = K u is linear: the free rows of the residual are the assembled
    // K, M and D times the free entries, plus what the clamped entries
    // (the supports' motion) give through the elements that hold them, so
    // no element stiffness is formed away from the supports.
    const auto clamped_only = [&](const Eigen::VectorXd& x) {
      Eigen::VectorXd c = x;
      for (std::size_t i = 0; i < m.dofs.free_index.size(); ++i)
        if (m.dofs.free_index[i] >= 0) c[i] = 0;
      return c;
    };
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(u.size());
    const Eigen::VectorXd v_c = v.size() != 0 ? clamped_only(v) : zero;
    rhs = restrict_to_free(m, residual(support_elements_, clamped_only(u), v_c, clamped_only(a), zero) - f_ext);
    const Eigen::VectorXd u_f = restrict_to_free(m, u);
    system_.rest_stiffness().multiply_add(1.0, u_f, rhs);
    if (system_.has_damping() && v.size() != 0) {
      const Eigen::VectorXd v_f = restrict_to_free(m, v);
      const MechanicalOptions& o = system_.options();
      if (o.damping_mass != 0) system_.mass().multiply_add(o.damping_mass, v_f, rhs);
      if (o.damping_stiffness != 0) system_.rest_stiffness().multiply_add(o.damping_stiffness, v_f, rhs);
    }
    rhs = -rhs;
  } else {
    rhs = -restrict_to_free(m, residual(all_elements_, u, v, a, f_ext));
  }
  mass_solver_->solve(rhs);
  for (std::size_t i = 0; i < m.dofs.free_index.size(); ++i)
    if (m.dofs.free_index[i] >= 0) a[i] = rhs[m.dofs.free_index[i]];
}

}  // namespace bbfem
