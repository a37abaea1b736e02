// Prescribed motion of clamped regions: the control point at rest X of a
// moving `fixed` region goes to
//   x(t) = c + R(a(t)) (X - c) + T(t),
// R(a) the rotation by the angle a about the unit axis n through the centre
// c, T and a piecewise linear in t (time_function.hpp). Its velocity and
// acceleration are exact derivatives of that map, with r = R(a) (X - c):
//   v = T' + a' n x r,   acc = T'' + a'' n x r + a'^2 n x (n x r),
// where T'' = a'' = 0 between kinks (a piecewise-linear path has no
// acceleration there; at a kink the velocity jumps).
//
// The clamped DOFs stay eliminated from the free system; the mechanical
// system evaluates these values at its time and adds their coupling to the
// free equations (mechanical_system.hpp).
#pragma once

#include <bbfem/fem/time_function.hpp>
#include <bbfem/mesh/tet_mesh.hpp>

#include <Eigen/Core>

#include <array>
#include <vector>

namespace bbfem {

/// One region's motion: translation T(t) and rotation angle a(t) [rad]
/// about `axis` through `center`; both parts optional (no translation: T =
/// 0; no rotation: a = 0).
struct MotionSpec {
  std::array<TimeFunction, 3> translation = {TimeFunction::constant(0), TimeFunction::constant(0),
                                             TimeFunction::constant(0)};
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // normalised when used; not zero
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  TimeFunction angle = TimeFunction::constant(0);
};

/// Translation of the points [t, x, y, z] as three time functions (same
/// times); throws InputError naming `key` and the point.
std::array<TimeFunction, 3> translation_path(const std::vector<std::array<double, 4>>& points,
                                             const std::string& key);

class PrescribedMotion {
 public:
  struct Region {
    MotionSpec spec;
    std::vector<int> nodes;  // control points it moves (each in one region only)
  };

  bool empty() const { return regions_.empty(); }
  /// Adds a region moving `nodes` (a control point already moved by an
  /// earlier region is taken over by this one). Throws InputError for a zero axis.
  void add(const MotionSpec& spec, const std::vector<int>& nodes);
  const std::vector<Region>& regions() const { return regions_; }
  /// Whether control point `node` moves.
  bool moves(int node) const { return node < static_cast<int>(owner_.size()) && owner_[node] >= 0; }

  /// Displacement x - X, velocity and acceleration of the moving control
  /// points at t (slopes of `side` at a kink) into the entries 3 node + c of
  /// full-length vectors (others untouched); null pointers are skipped.
  void evaluate(double t, Side side, const std::vector<Vec3>& rest, Eigen::VectorXd* u, Eigen::VectorXd* v,
                Eigen::VectorXd* a) const;
  /// The kinks of every path.
  std::vector<double> breakpoints() const;

 private:
  std::vector<Region> regions_;
  std::vector<int> owner_;  // per control point: its region, or -1
};

}  // namespace bbfem
