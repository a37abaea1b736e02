// Piecewise-linear functions of time, s(t) through the points (t_i, s_i):
// the scale of a load (`loads[].scale`, `gravity_scale`) and the paths of a
// prescribed motion (`fixed[].motion`). Constant before the first point and
// after the last one; a single point is a constant.
//
// Every t_i is a kink (a breakpoint) where ds/dt jumps. The adaptive
// integrators stop there and restart (a load ramp that ends is integrated to
// the tolerance on both sides, not across the kink); the slope at a kink is
// that of the segment on the requested side.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace bbfem {

/// Which segment's slope applies at a kink: the one that ends there
/// (before) or the one that starts there (after).
enum class Side { before, after };

class TimeFunction {
 public:
  /// The constant 1.
  TimeFunction() = default;
  /// Through `points` (t, s): at least one, strictly increasing finite
  /// times, finite values. Throws InputError naming `key` and the point,
  /// e.g. `loads[1].scale[2]: ...` (key "loads[1].scale").
  explicit TimeFunction(std::vector<std::array<double, 2>> points, const std::string& key = "time function");
  static TimeFunction constant(double s) {
    return TimeFunction(std::vector<std::array<double, 2>>{std::array<double, 2>{0.0, s}});
  }

  double value(double t) const;
  /// ds/dt of the segment holding t (0 outside the points); at a kink the
  /// segment on `side`.
  double slope(double t, Side side = Side::after) const;
  /// Whether s(t) is the same for every t.
  bool is_constant() const;
  /// The kinks: every t_i of a function that is not constant.
  std::vector<double> breakpoints() const;
  const std::vector<std::array<double, 2>>& points() const { return points_; }

 private:
  /// The segment [t_k, t_{k+1}] that holds t on `side`: k in [-1, n - 1],
  /// -1 before the first point, n - 1 after the last.
  int segment(double t, Side side) const;

  std::vector<std::array<double, 2>> points_ = {{{0.0, 1.0}}};
};

/// The sorted, distinct union of the breakpoints of several functions.
std::vector<double> merge_breakpoints(const std::vector<std::vector<double>>& lists);

}  // namespace bbfem
