// bbfem as a library: a corotational P2 cantilever through implicit Euler,
// IDA and ARKODE with the C++ API only, against the installed package.
//
//   cmake -S . -B build -G Ninja && cmake --build build && cmake --install build --prefix $HOME/bbfem
//   cmake -S examples/library_use -B build-library-use -DCMAKE_PREFIX_PATH=$HOME/bbfem
//   cmake --build build-library-use && build-library-use/library_use
//
// A steel beam (1 x 0.1 x 0.1 m, E = 200 GPa, nu = 0.3, rho = 7800) is meshed
// in code as a 10 x 1 x 1 box, clamped at x = 0 and released from rest under
// gravity. One MechanicalSystem is built once and integrated to the same
// time by each integrator, all through one interface (make_integrator on an
// options variant) from the same initial state; each prints one line,
// `<method> <tip uz>`, the vertical displacement at the centre of the free
// end. The three agree to well under 1 %: the package test checks it.
//
// What it shows: building a model from plain C++ values (no scene file),
// the one owner of the material choice (MaterialSpec::model), and that a
// program using the integrators needs only
// find_package(bbfem COMPONENTS integrators): no CGAL, no JSON library.
#include <bbfem/bbfem.hpp>
#include <bbfem/integrators/make_integrator.hpp>

#include <Eigen/Core>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <initializer_list>
#include <optional>
#include <utility>

int main() {
  try {
    bbfem::MaterialSpec steel;
    steel.model = bbfem::MaterialSpec::Model::corotational;
    steel.young = 2e11;
    steel.poisson = 0.3;
    steel.density = 7800;
    bbfem::FixedSpec clamp;  // every component of the control points on x = 0
    clamp.box = {Eigen::Vector3d(-1e-9, -1, -1), Eigen::Vector3d(1e-9, 1, 1)};

    bbfem::Model model = bbfem::make_model(
        bbfem::box_mesh(Eigen::Vector3d(1, 0.1, 0.1), {10, 1, 1}), 2, steel, {clamp});
    const Eigen::VectorXd f =
        bbfem::restrict_to_free(model, bbfem::gravity_load(model, Eigen::Vector3d(0, 0, -9.81)));
    // The system owns the model from here on; system.model() reads it.
    bbfem::MechanicalSystem system(std::move(model), bbfem::MechanicalOptions{}, f);

    const Eigen::Vector3d tip(1, 0.05, 0.05);
    const std::optional<bbfem::ProbeLocation> at = bbfem::locate_point(system.model().mesh, tip);
    if (!at) {
      std::fprintf(stderr, "library_use: the tip (1, 0.05, 0.05) is not in the mesh\n");
      return EXIT_FAILURE;
    }

    // The beam's first bending period is about 12 ms; 5 ms takes it close
    // to its largest sag (twice the static one) in a few seconds. Euler is
    // first order and damps: at dt = 1e-5 it is within 0.2 % of the adaptive
    // methods here (at 1e-4, 2.4 %). The sudden load also excites stiff
    // axial and higher bending modes; rtol 1e-5 with atol 1e-8 m (and the
    // default velocity tolerance, atol * c / h) leaves the ones the mesh does
    // not resolve alone.
    const double t_end = 5e-3;
    bbfem::ImplicitEulerOptions euler;
    euler.dt = 1e-5;
    euler.full_newton = true;
    bbfem::IdaOptions ida;
    ida.rtol = 1e-5;
    ida.atol = 1e-8;
    bbfem::ArkodeOptions ark;
    ark.rtol = 1e-5;
    ark.atol = 1e-8;

    for (const bbfem::IntegratorOptions& options :
         {bbfem::IntegratorOptions(euler), bbfem::IntegratorOptions(ida),
          bbfem::IntegratorOptions(ark)}) {
      auto integrator = bbfem::make_integrator(options, system);  // KLU by default
      bbfem::State s{0.0, Eigen::VectorXd::Zero(system.size()), Eigen::VectorXd::Zero(system.size())};
      integrator->step_to(s, t_end);
      // u over the free DOFs; the probe evaluates the BB field over all
      // control points (clamped ones at zero).
      const Eigen::Vector3d u_tip =
          bbfem::evaluate_field(system.model(), *at, bbfem::expand_from_free(system.model(), s.u));
      std::printf("%s %.9e\n", integrator->method().c_str(), u_tip.z());
    }
    return EXIT_SUCCESS;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "library_use: %s\n", e.what());
    return EXIT_FAILURE;
  }
}
