#include "divergence_check.hpp"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace bbfem::cli {

namespace {
double energy_scale(const EnergyRow& e) {
  return e.kinetic + e.elastic + std::abs(e.gravity) + std::abs(e.external_work);
}

[[noreturn]] void diverged(const std::string& reason) { throw std::runtime_error("diverged: " + reason); }
}  // namespace

DivergenceCheck::DivergenceCheck(const Model& model, bool energy, const DivergenceLimits& limits)
    : model_(model), energy_(energy), limits_(limits) {}

void DivergenceCheck::start(const EnergyRow& e) {
  total0_ = e.total();
  reference_ = energy_scale(e);
}

void DivergenceCheck::check(const Eigen::VectorXd& u_full, const Eigen::VectorXd& v_full, const EnergyRow& e) {
  if (!u_full.allFinite() || !v_full.allFinite() || !std::isfinite(e.total()))
    diverged("the state is not finite");

  double worst = 0;
  int worst_element = -1;
  for (int el = 0; el < model_.mesh.num_tets(); ++el) {
    const Eigen::Matrix3d F = corner_deformation_gradient(model_, el, u_full);
    const Eigen::Vector3d sigma = Eigen::JacobiSVD<Eigen::Matrix3d>(F).singularValues();
    const double strain = (sigma.array() - 1.0).abs().maxCoeff();
    if (strain > worst) {
      worst = strain;
      worst_element = el;
    }
  }
  if (worst > limits_.max_strain) {
    std::ostringstream s;
    s << "strain " << worst << " in element " << worst_element
      << " (max |sigma_i - 1| of its corner deformation gradient) exceeds the bound " << limits_.max_strain;
    diverged(s.str());
  }

  reference_ = std::max(reference_, energy_scale(e));
  if (!energy_) return;
  const double growth = e.total() - total0_;
  const double bound = limits_.max_energy_growth * reference_ + limits_.energy_floor;
  if (growth > bound) {
    std::ostringstream s;
    s << "the energy of an undamped scene grew by " << growth << " J (total " << e.total() << " J from "
      << total0_ << " J), beyond the bound " << bound << " J (" << limits_.max_energy_growth
      << " x the largest kinetic + elastic + |gravity| + |external_work| so far)";
    diverged(s.str());
  }
}

}  // namespace bbfem::cli
