// The plain C++ values a model is built from: regions (axis-aligned boxes),
// the material with its per-region parameters, clamps and face loads. The
// scene parser maps its JSON onto these; a library user fills them in code.
#pragma once

#include <bbfem/fem/prescribed_motion.hpp>
#include <bbfem/materials/corotation.hpp>

#include <Eigen/Core>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace bbfem {

/// Closed axis-aligned box [min, max].
struct Box {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  bool contains(const Eigen::Vector3d& x) const {
    return (x.array() >= min.array()).all() && (x.array() <= max.array()).all();
  }
};

/// Parameters that differ from the material's in a region: the tets whose
/// rest centroid lies in the box or, when `elements` is given, those tets
/// (0-based indices into the mesh's tets, in the mesh file's order). The
/// regions apply in order: the last one that holds a tet wins.
struct MaterialRegion {
  Box box;
  std::optional<double> young, poisson, density;
  std::optional<std::vector<int>> elements;
  /// A named element set of the mesh file (a .veg *SET) instead of indices:
  /// the caller resolves it into `elements` before make_model
  /// (resolve_element_sets in material_regions.hpp); make_model refuses a
  /// name still unresolved.
  std::string element_set;
};

/// The one owner of the material choice: the model keeps it and the
/// mechanical system builds its constitutive model from it.
struct MaterialSpec {
  /// neo_hookean: the compressible hyperelastic reference (neo_hookean.hpp),
  /// integrated with the rule of degree quadrature_degree.
  enum class Model { linear, corotational, neo_hookean } model = Model::linear;
  double young = 1e6;     // Pa, > 0
  double poisson = 0.3;   // in (-1, 0.5)
  double density = 1000;  // kg/m^3, > 0
  std::vector<MaterialRegion> regions;
  /// Corotational: det F at or below this uses the inversion-safe SVD
  /// (in [0, 1); 0: only for inverted elements).
  double inversion_threshold = 0.0;
  /// Corotational: the exact energy gradient (default) or the source paper's force.
  using Corotation = CorotationForce;
  Corotation corotation = Corotation::consistent;
  /// Neo-Hookean: the degree of the tet quadrature rule (element_quadrature.hpp),
  /// 0..5; -1: the default, exact for the small-strain stiffness (P1: the
  /// centroid, P2: the 4-point degree-2 rule).
  int quadrature_degree = -1;
};

/// Clamps the chosen displacement components of every control point whose
/// rest position lies in the box; with a motion (only when all three
/// components are clamped), they follow it instead of staying at rest.
struct FixedSpec {
  Box box;
  std::array<bool, 3> components = {true, true, true};
  std::optional<MotionSpec> motion = std::nullopt;
};

/// A total force spread as a uniform traction over the boundary faces that
/// lie in the box (see traction_load).
struct LoadSpec {
  Box box;
  Eigen::Vector3d total_force = Eigen::Vector3d::Zero();
  /// The load at time t is scale(t) total_force (1 by default).
  TimeFunction scale;
};

}  // namespace bbfem
