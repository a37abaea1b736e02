// Everything a scene needs before the first step, checked before any output
// is written: the mesh, the model, the loads and the probe locations.
#pragma once

#include <bbfem/fem/boundary.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/fem/probe.hpp>
#include <bbfem/scene/scene.hpp>

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace bbfem::cli {

struct Problem {
  Scene scene;
  std::shared_ptr<const Model> model;  // shared with the mechanical system
  /// External loads over all DOFs: body force of gravity and face tractions,
  /// kept apart so energies can be split.
  Eigen::VectorXd gravity_force;  // zero-sized when the scene has no gravity
  Eigen::VectorXd traction_force; // zero-sized when the scene has no loads
  std::vector<ProbeLocation> probes;
  /// Initial state over the free DOFs: initial.scale applied to the rest
  /// shape about its centroid, and initial.velocity (uniform, or angular
  /// about the centroid). Both maps are affine, so evaluating them at the
  /// control points' rest positions gives the exact BB coefficients.
  /// initial.twist (applied first) is not affine: its rotation evaluated at
  /// the control points approximates the twisted shape (exact at vertices).
  Eigen::VectorXd u0, v0;
  double seconds_setup = 0;
};

/// Reads the mesh (box, file, or a surface meshed by CGAL Mesh_3), builds
/// the model and loads, locates the probes. Throws naming the scene key or
/// the file on any bad input. A surface's tet mesh is cached in
/// <out_dir>/mesh-cache/ (no cache when out_dir is empty).
Problem set_up(const Scene& scene, const std::string& out_dir = "");

/// Total external load over the free DOFs.
Eigen::VectorXd external_load(const Problem& problem);

}  // namespace bbfem::cli
