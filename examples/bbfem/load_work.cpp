#include "load_work.hpp"

#include <algorithm>

namespace bbfem::cli {

LoadWork::LoadWork(const Problem& p) {
  if (p.gravity_force.size() && !p.scene.gravity_scale.is_constant())
    terms_.push_back({&p.gravity_force, &p.scene.gravity_scale});
  for (std::size_t k = 0; k < p.load_forces.size(); ++k)
    if (!p.scene.loads[k].scale.is_constant()) terms_.push_back({&p.load_forces[k], &p.scene.loads[k].scale});
}

void LoadWork::sample(double t, const Eigen::VectorXd& u_full) {
  if (terms_.empty()) return;
  std::vector<double> g;
  for (const Term& term : terms_) g.push_back(term.force->dot(u_full));
  if (started_ && t > t_) {
    for (std::size_t j = 0; j < terms_.size(); ++j) {
      // Pieces of [t_, t] between the kinks: s' constant on each, F.u linear.
      std::vector<double> cuts{t_};
      for (double b : terms_[j].scale->breakpoints())
        if (b > t_ && b < t) cuts.push_back(b);
      cuts.push_back(t);
      const auto g_at = [&](double x) { return g_[j] + (g[j] - g_[j]) * (x - t_) / (t - t_); };
      for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
        const double a = cuts[k], b = cuts[k + 1];
        correction_ += terms_[j].scale->slope(0.5 * (a + b)) * (b - a) * 0.5 * (g_at(a) + g_at(b));
      }
    }
  }
  started_ = true;
  t_ = t;
  g_ = std::move(g);
}

void LoadWork::save(std::map<std::string, double>& reals) const {
  if (terms_.empty() || !started_) return;
  reals["load_work.correction"] = correction_;
  reals["load_work.t"] = t_;
  for (std::size_t j = 0; j < g_.size(); ++j) reals["load_work.g" + std::to_string(j)] = g_[j];
}

void LoadWork::restore(const std::map<std::string, double>& reals) {
  const auto it = reals.find("load_work.correction");
  if (terms_.empty() || it == reals.end()) return;
  correction_ = it->second;
  t_ = reals.at("load_work.t");
  g_.assign(terms_.size(), 0.0);
  for (std::size_t j = 0; j < g_.size(); ++j) {
    const auto g = reals.find("load_work.g" + std::to_string(j));
    if (g != reals.end()) g_[j] = g->second;
  }
  started_ = true;
}

}  // namespace bbfem::cli
