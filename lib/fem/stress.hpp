// Stress and strain fields of a deformed body for output: per element at
// its centroid, and per control point (the points of a VTU frame: vertices
// and, for p = 2, edge midpoints) averaged over the elements that hold it,
// each element evaluated at that point (not its centroid value), with the
// material's own stress (Material::stress_strain: Hooke's law for the linear
// material, R sigma_c R^T for the corotational one).
//
// Derived scalars: the von Mises stress
//   sigma_vm = sqrt(3/2 s:s),  s = sigma - tr(sigma)/3 I
// (= sqrt(((s1-s2)^2 + (s2-s3)^2 + (s3-s1)^2)/2) in principal stresses), and
// the principal values of a symmetric tensor (eigenvalues, largest first).
#pragma once

#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/io/vtu_writer.hpp>

#include <Eigen/Core>

#include <vector>

namespace bbfem {

struct StressField {
  /// Per element, at the centroid b = (1/4, 1/4, 1/4, 1/4).
  std::vector<Eigen::Matrix3d> element_stress, element_strain;
  /// Per control point (numbered like model().space), the mean over the
  /// elements holding it of their values at its barycentric coordinates
  /// (a corner's unit vector, an edge's midpoint (1/2, 1/2)).
  std::vector<Eigen::Matrix3d> node_stress, node_strain;
};

/// The field at displacement u_full (3 entries per control point, clamped
/// ones included: expand_from_free(model, u) for free DOFs u and supports
/// at rest). Element loop in parallel; the node means are summed in
/// element order (the same result with any thread count).
StressField stress_field(const MechanicalSystem& system, const Eigen::VectorXd& u_full);

/// sqrt(3/2 s:s) of the deviator s of sigma.
double von_mises(const Eigen::Matrix3d& sigma);

/// Eigenvalues of the symmetric part of a, largest first.
Eigen::Vector3d principal_values(const Eigen::Matrix3d& a);

/// Appends the field to a VTU frame's arrays, as cell data (per element)
/// and point data (per control point) of the same names: `stress` (the
/// Cauchy stress, 9 components, row-major), `von_mises` (1) and
/// `principal_strain` (3, largest first).
void add_stress_arrays(const StressField& field, VtuFields& fields);

}  // namespace bbfem
