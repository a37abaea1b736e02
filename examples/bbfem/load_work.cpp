#include "load_work.hpp"

#include <algorithm>
#include <array>

namespace bbfem::cli {

LoadWork::LoadWork(const Problem& p) {
  if (p.gravity_force.size() && !p.scene.gravity_scale.is_constant())
    terms_.push_back({&p.gravity_force, &p.scene.gravity_scale});
  for (std::size_t k = 0; k < p.load_forces.size(); ++k)
    if (!p.scene.loads[k].scale.is_constant()) terms_.push_back({&p.load_forces[k], &p.scene.loads[k].scale});
}

namespace {
/// int_0^x of the cubic Hermite basis h00, h10, h01, h11 on [0, 1].
std::array<double, 4> hermite_integrals(double x) {
  const double x2 = x * x, x3 = x2 * x, x4 = x3 * x;
  return {x4 / 2 - x3 + x, x4 / 4 - 2 * x3 / 3 + x2 / 2, -x4 / 2 + x3, x4 / 4 - x3 / 3};
}
}  // namespace

void LoadWork::sample(double t, const Eigen::VectorXd& u_full, const Eigen::VectorXd& v_full) {
  if (terms_.empty()) return;
  std::vector<double> g, rate;
  for (const Term& term : terms_) {
    g.push_back(term.force->dot(u_full));
    rate.push_back(term.force->dot(v_full));
  }
  if (started_ && t > t_) {
    const double H = t - t_;
    for (std::size_t j = 0; j < terms_.size(); ++j) {
      // Pieces of [t_, t] between the kinks: s' constant on each.
      std::vector<double> cuts{t_};
      for (double b : terms_[j].scale->breakpoints())
        if (b > t_ && b < t) cuts.push_back(b);
      cuts.push_back(t);
      const std::array<double, 4> c = {g_[j], H * rate_[j], g[j], H * rate[j]};
      for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
        const double a = cuts[k], b = cuts[k + 1];
        const auto Ia = hermite_integrals((a - t_) / H), Ib = hermite_integrals((b - t_) / H);
        double integral = 0;  // int_a^b g dt
        for (int i = 0; i < 4; ++i) integral += c[i] * (Ib[i] - Ia[i]) * H;
        correction_ += terms_[j].scale->slope(0.5 * (a + b)) * integral;
      }
    }
  }
  started_ = true;
  t_ = t;
  g_ = std::move(g);
  rate_ = std::move(rate);
}

void LoadWork::save(std::map<std::string, double>& reals) const {
  if (terms_.empty() || !started_) return;
  reals["load_work.correction"] = correction_;
  reals["load_work.t"] = t_;
  for (std::size_t j = 0; j < g_.size(); ++j) {
    reals["load_work.g" + std::to_string(j)] = g_[j];
    reals["load_work.rate" + std::to_string(j)] = rate_[j];
  }
}

void LoadWork::restore(const std::map<std::string, double>& reals) {
  const auto it = reals.find("load_work.correction");
  if (terms_.empty() || it == reals.end()) return;
  correction_ = it->second;
  t_ = reals.at("load_work.t");
  g_.assign(terms_.size(), 0.0);
  rate_.assign(terms_.size(), 0.0);
  for (std::size_t j = 0; j < g_.size(); ++j) {
    const auto g = reals.find("load_work.g" + std::to_string(j));
    if (g != reals.end()) g_[j] = g->second;
    const auto r = reals.find("load_work.rate" + std::to_string(j));
    if (r != reals.end()) rate_[j] = r->second;
  }
  started_ = true;
}

}  // namespace bbfem::cli
