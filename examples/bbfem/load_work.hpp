// The work of loads that vary in time, for energy.csv. A load s(t) F does
// the work int s F.v dt = s F.u - int s' F.u dt (by parts, from the rest
// shape as energy.csv's other terms). The first term is exact at every
// output time; the second, zero for constant scales (so constant loads keep
// their exact work), is integrated here between output times with s'
// constant between kinks (each output interval split at them) and g = F.u
// the cubic Hermite interpolant of its values and rates g' = F.v at the two
// output times: exact for cubic g (a load ramped in from rest starts as
// g ~ t^3), fourth order in output_every otherwise.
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

  /// Adds the interval from the previous sample to t, u_full and v_full
  /// the displacement and velocity over all DOFs at t (the first call only
  /// samples).
  void sample(double t, const Eigen::VectorXd& u_full, const Eigen::VectorXd& v_full);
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
  std::vector<double> g_, rate_;  // F_j.u and F_j.v at t_
  double correction_ = 0;
};

}  // namespace bbfem::cli
