// Stress output fields; see stress.hpp.
//
// Tests (tests/test_stress.cpp): a uniform stretch gives the closed-form
// sigma, von Mises value and principal strains at every element and node
// (P1, P2, linear and corotational); a rigidly rotated stretched body gives
// R sigma R^T with the corotational material.
#include <bbfem/fem/stress.hpp>

#include <bbfem/util/parallel.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>

namespace bbfem {

namespace {
/// The barycentric coordinates of an element's local nodes (BB order:
/// corners, then the midpoints of edges 01, 02, 03, 12, 13, 23).
std::vector<Eigen::Vector4d> node_points(int nodes_per_element) {
  std::vector<Eigen::Vector4d> b;
  for (int c = 0; c < 4; ++c) b.push_back(Eigen::Vector4d::Unit(c));
  if (nodes_per_element == 10)
    for (const auto& ed : kTetEdges) b.push_back(0.5 * (Eigen::Vector4d::Unit(ed[0]) + Eigen::Vector4d::Unit(ed[1])));
  return b;
}
}  // namespace

StressField stress_field(const MechanicalSystem& system, const Eigen::VectorXd& u_full) {
  const Model& m = system.model();
  const int ne = m.mesh.num_tets(), npe = m.space.nodes_per_element, ncp = m.space.num_control_points();
  std::vector<Eigen::Vector4d> points = node_points(npe);
  points.push_back(Eigen::Vector4d::Constant(0.25));  // the centroid, last
  std::vector<std::vector<StressStrain>> values(ne);
#pragma omp parallel for schedule(static) if (ne >= kMinParallelElements)
  for (int e = 0; e < ne; ++e) values[e] = system.element_stress_strain(e, u_full, points);

  StressField out;
  out.element_stress.resize(ne);
  out.element_strain.resize(ne);
  out.node_stress.assign(ncp, Eigen::Matrix3d::Zero());
  out.node_strain.assign(ncp, Eigen::Matrix3d::Zero());
  std::vector<int> count(ncp, 0);
  for (int e = 0; e < ne; ++e) {
    out.element_stress[e] = values[e].back().cauchy;
    out.element_strain[e] = values[e].back().strain;
    const int* nodes = m.space.nodes(e);
    for (int i = 0; i < npe; ++i) {
      out.node_stress[nodes[i]] += values[e][i].cauchy;
      out.node_strain[nodes[i]] += values[e][i].strain;
      ++count[nodes[i]];
    }
  }
  for (int n = 0; n < ncp; ++n)
    if (count[n] > 0) {
      out.node_stress[n] /= count[n];
      out.node_strain[n] /= count[n];
    }
  return out;
}

double von_mises(const Eigen::Matrix3d& sigma) {
  Eigen::Matrix3d s = 0.5 * (sigma + sigma.transpose());
  s.diagonal().array() -= s.trace() / 3;
  return std::sqrt(1.5 * s.squaredNorm());
}

Eigen::Vector3d principal_values(const Eigen::Matrix3d& a) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (a + a.transpose()), Eigen::EigenvaluesOnly);
  const Eigen::Vector3d ascending = eig.eigenvalues();
  return ascending.reverse();
}

namespace {
void append(const std::vector<Eigen::Matrix3d>& stress, const std::vector<Eigen::Matrix3d>& strain,
            std::vector<VtuFields::Array>& arrays) {
  VtuFields::Array sigma{"stress", 9, {}}, vm{"von_mises", 1, {}}, eps{"principal_strain", 3, {}};
  sigma.values.reserve(9 * stress.size());
  for (std::size_t i = 0; i < stress.size(); ++i) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) sigma.values.push_back(stress[i](r, c));
    vm.values.push_back(von_mises(stress[i]));
    const Eigen::Vector3d p = principal_values(strain[i]);
    eps.values.insert(eps.values.end(), p.data(), p.data() + 3);
  }
  arrays.push_back(std::move(sigma));
  arrays.push_back(std::move(vm));
  arrays.push_back(std::move(eps));
}
}  // namespace

void add_stress_arrays(const StressField& field, VtuFields& fields) {
  append(field.element_stress, field.element_strain, fields.cell_arrays);
  append(field.node_stress, field.node_strain, fields.point_arrays);
}

}  // namespace bbfem
