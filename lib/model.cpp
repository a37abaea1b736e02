#include "model.hpp"

#include "corotation.hpp"

#include <sstream>
#include <stdexcept>

namespace bbfem {

namespace {
template <typename F>
decltype(auto) with_degree(int degree, F&& f) {
  if (degree == 1) return f(std::integral_constant<int, 1>{});
  return f(std::integral_constant<int, 2>{});
}

Eigen::Matrix<double, 3, 4> corners(const TetMesh& mesh, int e) {
  Eigen::Matrix<double, 3, 4> x;
  for (int c = 0; c < 4; ++c) x.col(c) = mesh.vertices[mesh.tets[e][c]];
  return x;
}
}  // namespace

Model make_model(TetMesh mesh, int degree, const MaterialSpec& material,
                 const std::vector<FixedSpec>& fixed, const std::string& source) {
  Model m;
  m.mesh = std::move(mesh);
  m.space = make_bb_space(m.mesh, degree);
  const int ne = m.mesh.num_tets();
  m.elements.resize(ne);
  for (int e = 0; e < ne; ++e) {
    const Eigen::Matrix<double, 3, 4> x = corners(m.mesh, e);
    const Eigen::Vector3d centroid = x.rowwise().mean();
    double E = material.young, nu = material.poisson, rho = material.density;
    for (const MaterialRegion& r : material.regions)
      if (r.box.contains(centroid)) {
        E = r.young.value_or(E);
        nu = r.poisson.value_or(nu);
        rho = r.density.value_or(rho);
      }
    m.elements[e].geometry = element_geometry(x);
    // Element matrices scale with the signed volume: an inverted rest tet
    // would silently flip them.
    if (!(m.elements[e].geometry.volume > 0))
      throw std::invalid_argument(source + ": tetrahedron " + std::to_string(e) +
                                  " has a non-positive rest volume (validate the mesh first)");
    m.elements[e].lame = lame_from_young_poisson(E, nu);
    m.elements[e].density = rho;
  }
  const int nn = m.space.num_control_points();
  std::vector<bool> clamped(3 * static_cast<std::size_t>(nn), false);
  for (std::size_t k = 0; k < fixed.size(); ++k) {
    int hits = 0;
    for (int n = 0; n < nn; ++n)
      if (fixed[k].box.contains(m.space.rest_positions[n])) {
        ++hits;
        for (int c = 0; c < 3; ++c)
          if (fixed[k].components[c]) clamped[3 * n + c] = true;
      }
    if (hits == 0) {
      std::ostringstream s;
      s << source << ": fixed[" << k << "]: the region contains no control point of the mesh";
      throw std::runtime_error(s.str());
    }
  }
  m.dofs = make_dof_map(nn, clamped);
  build_pattern(m.space, m.dofs, m.pattern, m.scatter);
  return m;
}

Eigen::MatrixXd element_stiffness(const Model& model, int e) {
  const ElementData& d = model.elements[e];
  return with_degree(model.degree(), [&](auto P) -> Eigen::MatrixXd {
    return stiffness_matrix<decltype(P)::value>(d.geometry, d.lame);
  });
}

void assemble_stiffness(const Model& model, CscMatrix& K) {
  K = model.pattern;
  with_degree(model.degree(), [&](auto P) {
    constexpr int p = decltype(P)::value;
    for (int e = 0; e < model.mesh.num_tets(); ++e) {
      const ElementData& d = model.elements[e];
      const ElementMatrix<p> Ke = stiffness_matrix<p>(d.geometry, d.lame);
      scatter_add(model.space, model.dofs, model.scatter, e, Ke, 1.0, K);
    }
  });
}

void assemble_mass(const Model& model, CscMatrix& M) {
  M = model.pattern;
  with_degree(model.degree(), [&](auto P) {
    constexpr int p = decltype(P)::value;
    for (int e = 0; e < model.mesh.num_tets(); ++e) {
      const ElementData& d = model.elements[e];
      const ScalarElementMatrix<p> Me = mass_matrix<p>(d.geometry, d.density);
      scatter_add_scalar(model.space, model.dofs, model.scatter, e, Me, 1.0, M);
    }
  });
}

Eigen::VectorXd restrict_to_free(const Model& model, const Eigen::VectorXd& full) {
  Eigen::VectorXd out(model.num_free());
  for (std::size_t i = 0; i < model.dofs.free_index.size(); ++i)
    if (model.dofs.free_index[i] >= 0) out[model.dofs.free_index[i]] = full[i];
  return out;
}

Eigen::VectorXd expand_from_free(const Model& model, const Eigen::VectorXd& free) {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(model.dofs.free_index.size());
  for (std::size_t i = 0; i < model.dofs.free_index.size(); ++i)
    if (model.dofs.free_index[i] >= 0) out[i] = free[model.dofs.free_index[i]];
  return out;
}

Eigen::Matrix3d corner_deformation_gradient(const Model& model, int e, const Eigen::VectorXd& u) {
  Eigen::Matrix<double, 3, 4> x = corners(model.mesh, e);
  for (int c = 0; c < 4; ++c) x.col(c) += u.segment<3>(3 * model.mesh.tets[e][c]);
  return corner_deformation_gradient(x, model.elements[e].geometry.grad_lambda);
}

Eigen::VectorXd gravity_load(const Model& model, const Eigen::Vector3d& g) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(model.space.num_control_points()));
  const int N = model.space.nodes_per_element;
  for (int e = 0; e < model.mesh.num_tets(); ++e) {
    const ElementData& d = model.elements[e];
    const Eigen::Vector3d fe = d.density * integral(model.degree(), d.geometry.volume) * g;
    for (int i = 0; i < N; ++i) f.segment<3>(3 * model.space.nodes(e)[i]) += fe;
  }
  return f;
}

}  // namespace bbfem
