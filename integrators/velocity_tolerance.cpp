#include <bbfem/integrators/velocity_tolerance.hpp>

#include <algorithm>
#include <cmath>

namespace bbfem {

double mesh_wave_frequency(const Model& model) {
  double speed2 = 0, volume = 0;
  for (const ElementData& d : model.elements) {
    speed2 = std::max(speed2, (d.lame.lambda + 2 * d.lame.mu) / d.density);
    volume += std::abs(d.geometry.volume);
  }
  const double mean_volume = volume / static_cast<double>(model.elements.size());
  const double h = std::cbrt(6 * std::sqrt(2.0) * mean_volume);  // regular tet: V = a^3 / (6 sqrt 2)
  return std::sqrt(speed2) / h;
}

double default_atol_velocity(const Model& model, double atol) { return atol * mesh_wave_frequency(model); }

}  // namespace bbfem
