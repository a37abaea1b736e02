// The discretized elastic body: mesh, BB space, per-element rest data,
// free-DOF numbering and the matrix pattern shared by every assembled matrix.
#pragma once

#include <bbfem/bb/bb_space.hpp>
#include <bbfem/fem/dof_map.hpp>
#include <bbfem/fem/element.hpp>
#include <bbfem/fem/model_spec.hpp>
#include <bbfem/fem/parallel_assembly.hpp>
#include <bbfem/linalg/sparse_matrix.hpp>
#include <bbfem/mesh/tet_mesh.hpp>

#include <Eigen/Core>

#include <vector>

namespace bbfem {

struct ElementData {
  ElementGeometry geometry;  // of the rest shape
  Lame lame;
  double density = 0;
};

struct Model {
  TetMesh mesh;
  BBSpace space;
  std::vector<ElementData> elements;
  DofMap dofs;
  CscMatrix pattern;  // values zero; copy it to get a matrix to fill
  ScatterMap scatter;
  /// For the parallel element loops (parallel_assembly.hpp): elements in
  /// colours that share no control point, and each control point's elements.
  ElementColouring colouring;
  NodeIncidence incidence;
  /// The material the model was built with (parameters per element are in
  /// `elements`); the mechanical system takes its constitutive model from it.
  MaterialSpec material;
  /// The clamped control points that follow a prescribed motion (the
  /// `fixed` entries with a motion); empty when every clamp holds still.
  PrescribedMotion motion;

  int degree() const { return space.degree; }
  int num_free() const { return dofs.num_free; }
};

/// Builds the model: the BB space of the given degree (1 or 2), element
/// data with per-region material parameters (a region applies to the tets
/// whose centroid its box contains, or to its list of elements; the last
/// matching region wins), the free
/// DOFs left by the clamped regions, and the matrix pattern.
///
/// Validates its input first and throws InputError with a one-line message
/// `<source>: <what>: <problem>` (source "make_model" unless given, e.g. a
/// scene file's name): an empty mesh, a vertex index out of range, a vertex
/// no tet uses (its control point would make every matrix singular: drop
/// such vertices with remove_unused_vertices), a tet with a non-positive
/// rest volume, a degree other than 1 or 2, material parameters out of
/// range (`material.young`, `material.regions[2].poisson`, ...), a region's
/// element index out of range or element set not resolved
/// (`material.regions[k].elements`), a clamp
/// whose region holds no control point (`fixed[k]`), a motion on a clamp of
/// fewer than three components (`fixed[k].motion`).
Model make_model(TetMesh mesh, int degree, const MaterialSpec& material,
                 const std::vector<FixedSpec>& fixed, const std::string& source = "make_model");

/// Rest-shape linear-elastic stiffness K over the free DOFs.
void assemble_stiffness(const Model& model, CscMatrix& K);
/// Consistent mass M over the free DOFs.
void assemble_mass(const Model& model, CscMatrix& M);

/// Element stiffness of element e in local node order (3N x 3N, N = 4 or 10).
Eigen::MatrixXd element_stiffness(const Model& model, int e);

/// Free-DOF part of a vector over all 3 * control points entries.
Eigen::VectorXd restrict_to_free(const Model& model, const Eigen::VectorXd& full);
/// Vector over all control points from free values; clamped entries get
/// `clamped_value` entries (zero displacement by default).
Eigen::VectorXd expand_from_free(const Model& model, const Eigen::VectorXd& free);

/// Deformation gradient of the linear part of the displacement (the corner
/// control points only): F = I + sum_c u_c (x) grad(lambda_c).
Eigen::Matrix3d corner_deformation_gradient(const Model& model, int e, const Eigen::VectorXd& u_full);

/// Consistent body force of the acceleration field g over all DOFs.
Eigen::VectorXd gravity_load(const Model& model, const Eigen::Vector3d& g);

}  // namespace bbfem
