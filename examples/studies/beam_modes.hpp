// The cantilever of the modal-analysis study and tests: a P2 box beam with
// a 2:1 rectangular section clamped at x = 0, and which of its modes bend
// in which direction (read from the mode shape along the beam's axis).
// Shared by examples/studies/cantilever_modes.cpp (README, "Modal
// analysis") and tests/test_modes.cpp.
#pragma once

#include <bbfem/fem/beam_theory.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/fem/probe.hpp>
#include <bbfem/mesh/tet_mesh.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <vector>

namespace bbfem::study {

/// Thickness t along z (the weak bending direction), width b = 2 t along y.
struct ModalBeam {
  double length = 1, width = 0.1, thickness = 0.05;
  double young = 70e9, poisson = 0, density = 2700;
  /// Euler-Bernoulli / Timoshenko section for bending across direction c
  /// (1 = y: the strong direction, 2 = z: the weak one).
  BeamSection section(int c) const {
    return c == 2 ? rectangular_beam(length, width, thickness, young, poisson, density)
                  : rectangular_beam(length, thickness, width, young, poisson, density);
  }
};

/// The beam on mirrored 6-tet box cells (no axial-bending coupling from
/// the split), clamped at x = 0, linear material.
inline Model modal_beam_model(const ModalBeam& b, const std::array<int, 3>& cells, int degree = 2) {
  MaterialSpec m;
  m.young = b.young;
  m.poisson = b.poisson;
  m.density = b.density;
  FixedSpec clamp;
  clamp.box.min = Eigen::Vector3d(-1e-9, -1, -1);
  clamp.box.max = Eigen::Vector3d(1e-9, 1, 1);
  return make_model(box_mesh(Eigen::Vector3d(b.length, b.width, b.thickness), cells, Eigen::Vector3d::Zero(),
                             BoxSplit::mirrored),
                    degree, m, {clamp});
}

/// The bending order of a mode shape phi (free DOFs) in direction c
/// (1 = y, 2 = z), read from the displacement along the beam's axis
/// (y = b/2, z = t/2) at 41 points: 0 when the axis hardly moves (under
/// 0.3 of the largest control-point displacement: torsion) or moves
/// mostly in another direction (less than 10x the energy-like sum of the
/// other components), else 1 + the sign changes of u_c along it (mode n
/// of a cantilever has n - 1 nodes).
inline int bending_order(const ModalBeam& b, const Model& model, const Eigen::VectorXd& phi, int c) {
  const Eigen::VectorXd full = expand_from_free(model, phi);
  double max_all = 0, max_axis = 0, along = 0, across = 0, last = 0;
  for (Eigen::Index i = 0; i < full.size() / 3; ++i) max_all = std::max(max_all, full.segment<3>(3 * i).norm());
  std::vector<double> uc;
  const int samples = 41;
  for (int i = 0; i < samples; ++i) {
    const std::optional<ProbeLocation> at =
        locate_point(model.mesh, Eigen::Vector3d(b.length * i / (samples - 1), b.width / 2, b.thickness / 2));
    if (!at) throw std::runtime_error("bending_order: an axis point lies outside the mesh");
    const Eigen::Vector3d u = evaluate_field(model, *at, full);
    max_axis = std::max(max_axis, u.norm());
    along += u[c] * u[c];
    across += u.squaredNorm() - u[c] * u[c];
    uc.push_back(u[c]);
  }
  if (max_axis < 0.3 * max_all || along < 10 * across) return 0;
  int changes = 0;
  for (double v : uc) {
    if (std::abs(v) < 1e-6 * max_axis) continue;
    if (last != 0 && (v < 0) != (last < 0)) ++changes;
    last = v;
  }
  return changes + 1;
}

}  // namespace bbfem::study
