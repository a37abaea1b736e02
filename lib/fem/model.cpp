#include <bbfem/fem/model.hpp>

#include <bbfem/fem/degree.hpp>
#include <bbfem/materials/corotation.hpp>
#include <bbfem/util/error.hpp>
#include <bbfem/util/parallel.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace bbfem {

namespace {

[[noreturn]] void bad_input(const std::string& source, const std::string& key, const std::string& problem) {
  throw InputError(source + ": " + key + ": " + problem, source, 0, key);
}

void check_parameters(const std::string& source, const std::string& key, double young, double poisson,
                      double density) {
  if (!(young > 0) || !std::isfinite(young))
    bad_input(source, key + "young", "expected a positive Young's modulus, got " + std::to_string(young));
  if (!(poisson > -1 && poisson < 0.5))
    bad_input(source, key + "poisson", "expected a Poisson ratio in (-1, 0.5), got " + std::to_string(poisson));
  if (!(density > 0) || !std::isfinite(density))
    bad_input(source, key + "density", "expected a positive density, got " + std::to_string(density));
}

void validate(const TetMesh& mesh, int degree, const MaterialSpec& material, const std::string& source) {
  if (!supported_degree(degree)) bad_input(source, "degree", "expected 1 or 2, got " + std::to_string(degree));
  if (mesh.tets.empty()) bad_input(source, "mesh", "has no tetrahedra");
  std::vector<char> used(mesh.vertices.size(), 0);
  for (std::size_t t = 0; t < mesh.tets.size(); ++t)
    for (int v : mesh.tets[t]) {
      if (v < 0 || v >= mesh.num_vertices())
        bad_input(source, "mesh", "tetrahedron " + std::to_string(t) + " names vertex " + std::to_string(v) +
                                      " of " + std::to_string(mesh.num_vertices()));
      used[v] = 1;
    }
  const auto unused = std::count(used.begin(), used.end(), 0);
  if (unused > 0) {
    const auto first = std::find(used.begin(), used.end(), 0) - used.begin();
    bad_input(source, "mesh",
              std::to_string(unused) + " vertices are used by no tetrahedron (the first is vertex " +
                  std::to_string(first) + "); drop them with remove_unused_vertices()");
  }
  check_parameters(source, "material.", material.young, material.poisson, material.density);
  for (std::size_t k = 0; k < material.regions.size(); ++k) {
    const MaterialRegion& r = material.regions[k];
    const std::string key = "material.regions[" + std::to_string(k) + "]";
    check_parameters(source, key + ".", r.young.value_or(material.young),
                     r.poisson.value_or(material.poisson), r.density.value_or(material.density));
    if (!r.element_set.empty() && !r.elements)
      bad_input(source, key + ".elements", "element set '" + r.element_set + "' is not resolved into elements");
    if (r.elements)
      for (std::size_t i = 0; i < r.elements->size(); ++i) {
        const int e = (*r.elements)[i];
        if (e < 0 || e >= mesh.num_tets())
          bad_input(source, key + ".elements[" + std::to_string(i) + "]",
                    "element " + std::to_string(e) + " is out of range [0, " + std::to_string(mesh.num_tets() - 1) +
                        "] (the mesh has " + std::to_string(mesh.num_tets()) + " elements)");
      }
  }
  if (material.quadrature_degree < -1 || material.quadrature_degree > 5)
    bad_input(source, "material.quadrature_degree",
              "expected -1 (the default) or a degree in 0..5, got " + std::to_string(material.quadrature_degree));
  if (!(material.inversion_threshold >= 0 && material.inversion_threshold < 1))
    bad_input(source, "material.inversion_threshold",
              "expected a value in [0, 1), got " + std::to_string(material.inversion_threshold));
}

}  // namespace

Model make_model(TetMesh mesh, int degree, const MaterialSpec& material,
                 const std::vector<FixedSpec>& fixed, const std::string& source) {
  validate(mesh, degree, material, source);
  Model m;
  m.material = material;
  m.mesh = std::move(mesh);
  m.space = make_bb_space(m.mesh, degree);
  const int ne = m.mesh.num_tets();
  m.elements.resize(ne);
  // Membership of the regions given by element, one flag per tet.
  std::vector<std::vector<char>> in_region(material.regions.size());
  for (std::size_t k = 0; k < material.regions.size(); ++k)
    if (const auto& list = material.regions[k].elements) {
      in_region[k].assign(ne, 0);
      for (int e : *list) in_region[k][e] = 1;
    }
  for (int e = 0; e < ne; ++e) {
    const Eigen::Matrix<double, 3, 4> x = tet_corners(m.mesh, e);
    const Eigen::Vector3d centroid = x.rowwise().mean();
    double E = material.young, nu = material.poisson, rho = material.density;
    for (std::size_t k = 0; k < material.regions.size(); ++k) {
      const MaterialRegion& r = material.regions[k];
      if (r.elements ? in_region[k][e] != 0 : r.box.contains(centroid)) {
        E = r.young.value_or(E);
        nu = r.poisson.value_or(nu);
        rho = r.density.value_or(rho);
      }
    }
    m.elements[e].geometry = element_geometry(x);
    // Element matrices scale with the signed volume: an inverted rest tet
    // would silently flip them.
    if (!(m.elements[e].geometry.volume > 0))
      bad_input(source, "mesh", "tetrahedron " + std::to_string(e) +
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
      bad_input(source, "fixed[" + std::to_string(k) + "]", "the region contains no control point of the mesh");
    }
    if (fixed[k].motion) {
      const std::string key = "fixed[" + std::to_string(k) + "].motion";
      if (!(fixed[k].components[0] && fixed[k].components[1] && fixed[k].components[2]))
        bad_input(source, key, "a prescribed motion needs all three components clamped (components \"xyz\")");
      if (!(fixed[k].motion->axis.norm() > 0) || !fixed[k].motion->axis.allFinite())
        bad_input(source, key + ".rotation.axis", "expected a nonzero finite axis");
      std::vector<int> nodes;
      for (int n = 0; n < nn; ++n)
        if (fixed[k].box.contains(m.space.rest_positions[n])) nodes.push_back(n);
      m.motion.add(*fixed[k].motion, nodes);
    }
  }
  m.dofs = make_dof_map(nn, clamped);
  build_pattern(m.space, m.dofs, m.pattern, m.scatter);
  m.colouring = colour_elements(m.space);
  m.incidence = node_incidence(m.space);
  return m;
}

Eigen::MatrixXd element_stiffness(const Model& model, int e) {
  const ElementData& d = model.elements[e];
  return with_degree(model.degree(), [&](auto P) -> Eigen::MatrixXd {
    return stiffness_matrix<decltype(P)::value>(d.geometry, d.lame);
  });
}

namespace {
/// Scatters the element matrices make(e) into A in element order (the
/// serial loop's sums, with any thread count), computing them in parallel a
/// chunk of elements at a time so that the buffer stays small.
template <typename ElementMatrixT, typename Make, typename Scatter>
void assemble_in_order(int ne, const Make& make, const Scatter& scatter) {
  constexpr int kChunk = 512;
  std::vector<ElementMatrixT> chunk(std::min(ne, kChunk));
  for (int first = 0; first < ne; first += kChunk) {
    const int count = std::min(kChunk, ne - first);
#pragma omp parallel for schedule(static) if (ne >= kMinParallelElements)
    for (int k = 0; k < count; ++k) chunk[k] = make(first + k);
    for (int k = 0; k < count; ++k) scatter(first + k, chunk[k]);
  }
}
}  // namespace

void assemble_stiffness(const Model& model, CscMatrix& K) {
  K = model.pattern;
  with_degree(model.degree(), [&](auto P) {
    constexpr int p = decltype(P)::value;
    assemble_in_order<ElementMatrix<p>>(
        model.mesh.num_tets(),
        [&](int e) {
          const ElementData& d = model.elements[e];
          return stiffness_matrix<p>(d.geometry, d.lame);
        },
        [&](int e, const ElementMatrix<p>& Ke) { scatter_add(model.space, model.dofs, model.scatter, e, Ke, 1.0, K); });
  });
}

void assemble_mass(const Model& model, CscMatrix& M) {
  M = model.pattern;
  with_degree(model.degree(), [&](auto P) {
    constexpr int p = decltype(P)::value;
    assemble_in_order<ScalarElementMatrix<p>>(
        model.mesh.num_tets(),
        [&](int e) {
          const ElementData& d = model.elements[e];
          return mass_matrix<p>(d.geometry, d.density);
        },
        [&](int e, const ScalarElementMatrix<p>& Me) {
          scatter_add_scalar(model.space, model.dofs, model.scatter, e, Me, 1.0, M);
        });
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
  Eigen::Matrix<double, 3, 4> x = tet_corners(model.mesh, e);
  for (int c = 0; c < 4; ++c) x.col(c) += u.segment<3>(3 * model.mesh.tets[e][c]);
  return corner_deformation_gradient(x, model.elements[e].geometry.grad_lambda);
}

Eigen::VectorXd gravity_load(const Model& model, const Eigen::Vector3d& g) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(model.space.num_control_points()));
  with_degree(model.degree(), [&](auto P) {
    constexpr int p = decltype(P)::value;
    for (int e = 0; e < model.mesh.num_tets(); ++e) {
      const ElementData& d = model.elements[e];
      const ElementVector<p> fe = body_force<p>(d.geometry, d.density, g);
      const int* nodes = model.space.nodes(e);
      for (int i = 0; i < kNodes<p>; ++i) f.segment<3>(3 * nodes[i]) += fe.template segment<3>(3 * i);
    }
  });
  return f;
}

}  // namespace bbfem
