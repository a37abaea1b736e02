#include <bbfem/fem/prescribed_motion.hpp>

#include <bbfem/util/error.hpp>

#include <Eigen/Geometry>

#include <algorithm>

namespace bbfem {

std::array<TimeFunction, 3> translation_path(const std::vector<std::array<double, 4>>& points,
                                             const std::string& key) {
  std::array<std::vector<std::array<double, 2>>, 3> parts;
  for (const auto& p : points)
    for (int c = 0; c < 3; ++c) parts[c].push_back({p[0], p[c + 1]});
  return {TimeFunction(parts[0], key), TimeFunction(parts[1], key), TimeFunction(parts[2], key)};
}

void PrescribedMotion::add(const MotionSpec& spec, const std::vector<int>& nodes) {
  if (!(spec.axis.norm() > 0)) throw InputError("prescribed motion: the rotation axis is zero", {}, 0, "axis");
  Region r{spec, {}};
  r.spec.axis.normalize();
  const int index = static_cast<int>(regions_.size());
  for (int n : nodes) {
    if (n >= static_cast<int>(owner_.size())) owner_.resize(n + 1, -1);
    if (owner_[n] >= 0) {
      auto& theirs = regions_[owner_[n]].nodes;
      theirs.erase(std::remove(theirs.begin(), theirs.end(), n), theirs.end());
    }
    owner_[n] = index;
    r.nodes.push_back(n);
  }
  regions_.push_back(std::move(r));
}

void PrescribedMotion::evaluate(double t, Side side, const std::vector<Vec3>& rest, Eigen::VectorXd* u,
                                Eigen::VectorXd* v, Eigen::VectorXd* a) const {
  for (const Region& region : regions_) {
    const MotionSpec& m = region.spec;
    const Eigen::Vector3d T(m.translation[0].value(t), m.translation[1].value(t), m.translation[2].value(t));
    const Eigen::Vector3d dT(m.translation[0].slope(t, side), m.translation[1].slope(t, side),
                             m.translation[2].slope(t, side));
    const double angle = m.angle.value(t), rate = m.angle.slope(t, side);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, m.axis).toRotationMatrix();
    for (int n : region.nodes) {
      const Eigen::Vector3d r = R * (rest[n] - m.center);
      const Eigen::Vector3d w = m.axis.cross(r);
      if (u) u->segment<3>(3 * n) = m.center + r + T - rest[n];
      if (v) v->segment<3>(3 * n) = dT + rate * w;
      if (a) a->segment<3>(3 * n) = rate * rate * m.axis.cross(w);  // T'' = a'' = 0 between kinks
    }
  }
}

std::vector<double> PrescribedMotion::breakpoints() const {
  std::vector<std::vector<double>> lists;
  for (const Region& r : regions_) {
    for (const TimeFunction& f : r.spec.translation) lists.push_back(f.breakpoints());
    lists.push_back(r.spec.angle.breakpoints());
  }
  return merge_breakpoints(lists);
}

}  // namespace bbfem
