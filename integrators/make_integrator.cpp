#include <bbfem/integrators/make_integrator.hpp>

namespace bbfem {

std::unique_ptr<TimeIntegrator> make_integrator(const IntegratorOptions& options, MechanicalSystem& system,
                                                std::unique_ptr<LinearSolver> solver) {
  return std::visit(
      [&](const auto& o) -> std::unique_ptr<TimeIntegrator> {
        using O = std::decay_t<decltype(o)>;
        if constexpr (std::is_same_v<O, ImplicitEulerOptions>)
          return std::make_unique<ImplicitEuler>(system, o, std::move(solver));
        else if constexpr (std::is_same_v<O, IdaOptions>)
          return std::make_unique<IdaIntegrator>(system, o, std::move(solver));
        else if constexpr (std::is_same_v<O, ArkodeOptions>)
          return std::make_unique<ArkodeIntegrator>(system, o, std::move(solver));
        else
          return std::make_unique<GeneralizedAlpha>(system, o, std::move(solver));
      },
      options);
}

}  // namespace bbfem
