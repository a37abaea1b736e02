// The work of loads that vary in time, for energy.csv. A load s(t) F does
// the work int s F.v dt = s F.u - int s' F.u dt (by parts, u(0) = 0 taken
// from the rest shape as energy.csv's other terms are). The first term is
// exact at every output time; the second, zero for constant scales (so
// constant loads keep their exact work), is integrated here between output
// times by the trapezoid rule on F.u, with s' constant between the kinks
// (each output interval split at them): second order in output_every, so
// `total` of a scene with ramped loads is conserved to that accuracy.
#pragma once

#include "scene_setup.hpp"

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

namespace bbfem::cli {

class LoadWork {
 public:
  explicit LoadWork(const Problem& problem);

  /// Adds the interval from the previous sample to t, u_full the
  /// displacement over all DOFs at t (the first call only samples).
  void sample(double t, const Eigen::VectorXd& u_full);
  /// int_0^t sum_j s_j' F_j.u dt over gravity and the face loads so far.
  double correction() const { return correction_; }

  /// What a checkpoint keeps to continue the integral, as "load_work.*".
  void save(std::map<std::string, double>& reals) const;
  void restore(const std::map<std::string, double>& reals);

 private:
  struct Term {
    const Eigen::VectorXd* force;  // over all DOFs
    const TimeFunction* scale;
  };
  std::vector<Term> terms_;  // only those with a scale that varies
  bool started_ = false;
  double t_ = 0;
  std::vector<double> g_;  // F_j.u at t_
  double correction_ = 0;
};

}  // namespace bbfem::cli
