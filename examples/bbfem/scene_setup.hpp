// Everything a scene needs before the first step, checked before any output
// is written: the mesh, the model, the loads and the probe locations.
#pragma once

#include <bbfem/fem/boundary.hpp>
#include <bbfem/fem/mechanical_system.hpp>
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
  /// Each entry of `loads` alone over all DOFs (their sum is traction_force);
  /// loads[k].scale(t) and gravity_scale(t) scale them in time.
  std::vector<Eigen::VectorXd> load_forces;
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

/// Total external load over the free DOFs (every time function at 1).
Eigen::VectorXd external_load(const Problem& problem);

/// Whether a load or gravity of the scene has a time function that is not constant.
bool loads_vary(const Problem& problem);

/// The loads over the free DOFs with their time functions, for the
/// mechanical system: gravity and each face load with its scale, or, when
/// no scale varies, their constant sum as one load (as external_load).
std::vector<TimedLoad> timed_loads(const Problem& problem);

/// The external load over all DOFs at time t (gravity and face loads scaled
/// by their time functions at t).
Eigen::VectorXd external_load_full(const Problem& problem, double t);

}  // namespace bbfem::cli
