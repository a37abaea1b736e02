#include <bbfem/fem/time_function.hpp>

#include <bbfem/util/error.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace bbfem {

TimeFunction::TimeFunction(std::vector<std::array<double, 2>> points, const std::string& key)
    : points_(std::move(points)) {
  if (points_.empty()) throw InputError(key + ": expected at least one point [t, s]", {}, 0, key);
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const std::string at = key + "[" + std::to_string(i) + "]";
    if (!std::isfinite(points_[i][0]) || !std::isfinite(points_[i][1]))
      throw InputError(at + ": expected finite numbers [t, s]", {}, 0, at);
    if (i > 0 && !(points_[i][0] > points_[i - 1][0])) {
      std::ostringstream s;
      s << at << ": the times must increase strictly, got t = " << points_[i][0] << " after t = "
        << points_[i - 1][0];
      throw InputError(s.str(), {}, 0, at);
    }
  }
}

int TimeFunction::segment(double t, Side side) const {
  const int n = static_cast<int>(points_.size());
  // The first point with t_i > t (after) or t_i >= t (before).
  const auto first_after =
      side == Side::after
          ? std::upper_bound(points_.begin(), points_.end(), t,
                             [](double x, const std::array<double, 2>& p) { return x < p[0]; })
          : std::lower_bound(points_.begin(), points_.end(), t,
                             [](const std::array<double, 2>& p, double x) { return p[0] < x; });
  return std::min(static_cast<int>(first_after - points_.begin()) - 1, n - 1);
}

double TimeFunction::value(double t) const {
  const int n = static_cast<int>(points_.size());
  if (t <= points_.front()[0]) return points_.front()[1];
  if (t >= points_.back()[0]) return points_.back()[1];
  const int k = segment(t, Side::after);
  const auto& a = points_[k];
  const auto& b = points_[std::min(k + 1, n - 1)];
  const double w = (t - a[0]) / (b[0] - a[0]);
  return (1 - w) * a[1] + w * b[1];
}

double TimeFunction::slope(double t, Side side) const {
  const int k = segment(t, side);
  if (k < 0 || k + 1 >= static_cast<int>(points_.size())) return 0;
  const auto& a = points_[k];
  const auto& b = points_[k + 1];
  return (b[1] - a[1]) / (b[0] - a[0]);
}

bool TimeFunction::is_constant() const {
  return std::all_of(points_.begin(), points_.end(), [&](const auto& p) { return p[1] == points_.front()[1]; });
}

std::vector<double> TimeFunction::breakpoints() const {
  std::vector<double> out;
  if (is_constant()) return out;
  for (const auto& p : points_) out.push_back(p[0]);
  return out;
}

std::vector<double> merge_breakpoints(const std::vector<std::vector<double>>& lists) {
  std::vector<double> out;
  for (const auto& l : lists) out.insert(out.end(), l.begin(), l.end());
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace bbfem
