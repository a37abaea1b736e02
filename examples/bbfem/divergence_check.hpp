// When a time-dependent run has blown up. Checked by run_dynamic at every
// output time after t = 0; a failed check ends the run with status 1 and
// "completed": false, so a diverged state never passes for a result:
//   - the state (u, v) is not finite;
//   - an element's strain max_i |sigma_i - 1| (sigma_i the singular values of
//     its corner deformation gradient F, i.e. the corotated displacement
//     gradient, so that free fall and rigid spin are 0) exceeds max_strain;
//   - undamped scenes only: the energy balance total(t) - total(0) (total as
//     in energy.csv) exceeds max_energy_growth * E_ref + energy_floor, with
//     E_ref the largest kinetic + elastic + |gravity| + |external_work| seen
//     so far. The integrators conserve total to their tolerance (implicit
//     Euler and BDF lose energy), so growth of 5 % of the energy in play is
//     energy made by the integration, not by the physics, and a result that
//     cannot be trusted (an amplitude some 2.5 % too large): the run fails
//     and says to shorten the step or tighten the tolerances.
#pragma once

#include <bbfem/fem/model.hpp>
#include "outputs.hpp"

#include <Eigen/Core>

namespace bbfem::cli {

struct DivergenceLimits {
  double max_strain = 10;          // 1000 % strain
  double max_energy_growth = 0.05;  // fraction of E_ref
  double energy_floor = 1e-12;     // J, so that a body at rest never trips the energy check
};

class DivergenceCheck {
 public:
  /// energy: whether the scene is undamped (the energy check applies); the
  /// model must outlive the check.
  DivergenceCheck(const Model& model, bool energy, const DivergenceLimits& limits = {});

  /// Takes the energy reference of the initial state (not checked: it is the
  /// scene's input).
  void start(const EnergyRow& e);
  /// Throws std::runtime_error("diverged: <reason>") when the state at
  /// e.t fails a check. u and v hold 3 entries per control point.
  void check(const Eigen::VectorXd& u_full, const Eigen::VectorXd& v_full, const EnergyRow& e);

  /// The references a checkpoint keeps (total(0) and the largest E_ref so
  /// far) and their restoration on resume.
  double total0() const { return total0_; }
  double reference() const { return reference_; }
  void restore(double total0, double reference) {
    total0_ = total0;
    reference_ = reference;
  }

 private:
  const Model& model_;
  bool energy_;
  DivergenceLimits limits_;
  double total0_ = 0, reference_ = 0;
};

}  // namespace bbfem::cli
