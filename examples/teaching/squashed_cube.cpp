// Squashed cube: inversion recovery with corotational P2 elements.
//
//   build/bin/squashed_cube            # inverted start, scale z by -0.5
//   build/bin/squashed_cube 0.02       # flattened to 2 % of its height
//
// A free unit cube starts with its rest shape scaled by the factor in z
// about its centroid: every element is inverted (factor < 0) or almost flat.
// Corotation takes one rotation per element from the corner deformation
// gradient F = R S; where det F is at or below a threshold the rotation comes
// from an SVD with the reflection removed (Irving, Teran & Fedkiw 2004), so
// inverted elements push back towards their rest shape instead of towards
// the mirror image. Mass damping lets the cube settle; fixed-step implicit
// Euler (the linearized scheme: one linear solve per step) carries it there.
// The program prints how many elements needed the SVD as it recovers, and
// exits 0 when the cube is back in shape to 1e-6 of its size. "In shape"
// is the distance from the bottom centre to the top centre: the internal
// forces carry no net torque, but a deforming free body may still turn
// (its angular momentum stays 0, its orientation need not), and this one
// settles tilted by about 11 degrees.
#include <bbfem/integrators/implicit_euler.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>

using namespace bbfem;

int main(int argc, char** argv) {
  const double z_scale = argc > 1 ? std::atof(argv[1]) : -0.5;
  MaterialSpec rubber;
  rubber.model = MaterialSpec::Model::corotational;
  rubber.young = 1e5;
  rubber.poisson = 0.3;
  rubber.density = 1000;
  rubber.inversion_threshold = 0.1;
  const Model model = make_model(box_mesh(Vec3(1, 1, 1), {2, 2, 2}), 2, rubber, {});

  MechanicalOptions options;
  options.damping_mass = 4.0;
  MechanicalSystem system(model, options, Eigen::VectorXd::Zero(model.num_free()));

  // u0 = scale z about the centroid; v0 = 0.
  Eigen::VectorXd u_full(3 * model.space.num_control_points());
  for (int k = 0; k < model.space.num_control_points(); ++k) {
    const double z = model.space.rest_positions[k].z() - 0.5;
    u_full.segment<3>(3 * k) = Vec3(0, 0, (z_scale - 1) * z);
  }
  Eigen::VectorXd u = restrict_to_free(model, u_full), v = Eigen::VectorXd::Zero(model.num_free());

  ImplicitEulerOptions stepping;  // the linearized scheme, tol 1e-8, 20 iterations
  stepping.dt = 0.01;
  ImplicitEuler euler(system, stepping);
  double height = 0;
  for (int step = 1; step <= 400; ++step) {
    euler.step(u, v);
    const Eigen::VectorXd uf = expand_from_free(model, u);
    // Height: from the bottom-centre control point to the top-centre one,
    // signed by the orientation in z.
    Vec3 top = Vec3::Zero(), bottom = Vec3::Zero();
    for (int k = 0; k < model.space.num_control_points(); ++k) {
      const Vec3& X = model.space.rest_positions[k];
      if ((X - Vec3(0.5, 0.5, 1)).norm() < 1e-12) top = X + uf.segment<3>(3 * k);
      if ((X - Vec3(0.5, 0.5, 0)).norm() < 1e-12) bottom = X + uf.segment<3>(3 * k);
    }
    height = std::copysign((top - bottom).norm(), top.z() - bottom.z());
    if (step <= 5 || step % 50 == 0)
      std::printf("step %3d  t = %.2f  height %+.4f  SVD elements %d\n", step, step * 0.01, height,
                  system.counters().last_svd_fallbacks);
  }
  const bool ok = std::abs(height - 1.0) < 1e-6 && system.counters().last_svd_fallbacks == 0;
  std::printf("%s: height %.6f after 4 s\n", ok ? "recovered" : "NOT recovered", height);
  return ok ? 0 : 1;
}
