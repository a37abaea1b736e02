#include <bbfem/integrators/time_integrator.hpp>

#include <algorithm>
#include <cmath>

namespace bbfem {

std::vector<double> output_times(double t0, double t_end, double every) {
  if (!(every > 0)) throw InputError("output_times: the interval must be > 0");
  // t0 + k * every (not accumulated), the last one clipped to t_end; an
  // end within 1e-9 intervals of a multiple adds no sliver of an interval.
  std::vector<double> times;
  const long count = t_end > t0 ? std::lround(std::ceil((t_end - t0) / every - 1e-9)) : 0;
  for (long k = 1; k <= count; ++k) times.push_back(std::min(t_end, t0 + k * every));
  return times;
}

bool integrate(TimeIntegrator& integrator, State& state, const std::vector<double>& times,
               const Observer& observer) {
  if (observer && !observer(state, integrator)) return false;
  for (double t : times) {
    integrator.step_to(state, t);
    if (observer && !observer(state, integrator)) return false;
  }
  return true;
}

}  // namespace bbfem
