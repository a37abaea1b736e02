// Twisted bar: a bar twisted by 180 degrees and released.
//
//   build/bin/twisted_bar              # writes twisted_bar_out/ (VTU frames) in the current folder
//   build/bin/twisted_bar 90           # a 90-degree twist instead
//
// A 1 x 0.1 x 0.1 bar is clamped at x = 0; its initial shape is the rest
// shape rotated about the bar's axis by an angle growing linearly from 0 at
// the clamp to the given twist at the free end. Linear elasticity would see
// enormous strains in that shape (a rotation is not a small displacement);
// corotational elasticity sees only the actual twist, and the bar untwists,
// oscillating about its rest shape with damping. The control points of the
// initial shape are the twisted rest control points: the twist is not a
// polynomial, so this is its BB interpolant, not an exact representation.
// Prints the end's rotation angle over time (tracked continuously, so 360
// degrees is not 0) and writes frames for ParaView. Exits 0 when the bar has
// untwisted (the bound at the end).
#include <bbfem/integrators/implicit_euler.hpp>
#include <bbfem/io/vtu_writer.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

using namespace bbfem;

int main(int argc, char** argv) {
  const double twist = (argc > 1 ? std::atof(argv[1]) : 180.0) * M_PI / 180;
  MaterialSpec steel_like;
  steel_like.model = MaterialSpec::Model::corotational;
  steel_like.young = 1e6;
  steel_like.poisson = 0.3;
  steel_like.density = 1000;
  FixedSpec clamp;
  clamp.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
  const Model model = make_model(box_mesh(Vec3(1, 0.1, 0.1), {10, 1, 1}), 2, steel_like, {clamp});

  MechanicalOptions options;
  options.damping_mass = 1.0;
  MechanicalSystem system(model, options, Eigen::VectorXd::Zero(model.num_free()));

  const Vec3 axis_point(0, 0.05, 0.05);
  Eigen::VectorXd u_full(3 * model.space.num_control_points());
  for (int k = 0; k < model.space.num_control_points(); ++k) {
    const Vec3& X = model.space.rest_positions[k];
    const Eigen::Matrix3d Q = Eigen::AngleAxisd(twist * X.x(), Vec3::UnitX()).toRotationMatrix();
    u_full.segment<3>(3 * k) = axis_point + Q * (X - axis_point) - X;
  }
  Eigen::VectorXd u = restrict_to_free(model, u_full), v = Eigen::VectorXd::Zero(model.num_free());

  // The end's rotation: angle of the edge from (1, 0, 0) to (1, 0.1, 0),
  // read by atan2 in (-180, 180] and unwrapped: it is tracked at every step
  // (the end turns far less than 180 degrees in one), starting from the
  // imposed twist, so that a 360-degree twist is told from none.
  const int a = 10, b = 10 + 11;  // box vertex indices i + 11 j
  auto raw_end_angle = [&] {
    const Eigen::VectorXd uf = expand_from_free(model, u);
    const Vec3 d = (model.mesh.vertices[b] + uf.segment<3>(3 * b)) - (model.mesh.vertices[a] + uf.segment<3>(3 * a));
    return std::atan2(d.z(), d.y()) * 180 / M_PI;
  };
  double angle = twist * 180 / M_PI;
  auto track = [&] { angle += std::remainder(raw_end_angle() - angle, 360.0); };
  track();

  const std::string out = "twisted_bar_out";
  std::filesystem::create_directories(out);
  std::vector<std::pair<double, std::string>> frames;
  const double dt = 0.002;
  const int steps = 1000, last = 100;  // 2 s; "untwisted": over the last 0.2 s
  ImplicitEulerOptions stepping;  // full Newton, tol 1e-8, 20 iterations
  stepping.dt = dt;
  stepping.full_newton = true;
  ImplicitEuler euler(system, stepping);
  std::printf("t = 0.00  end angle %+7.2f deg\n", angle);
  double largest_late = 0;  // the largest |end angle| over the last 0.2 s
  for (int step = 1; step <= steps; ++step) {
    euler.step(u, v);
    track();
    if (step > steps - last) largest_late = std::max(largest_late, std::abs(angle));
    if (step % 50 == 0) {
      std::printf("t = %.2f  end angle %+7.2f deg  energy %.4g\n", step * dt, angle,
                  system.kinetic_energy(v) + system.elastic_energy(u));
      VtuFields fields;
      fields.displacement = expand_from_free(model, u);
      fields.velocity = expand_from_free(model, v);
      const std::string name = "frame_" + std::to_string(frames.size()) + ".vtu";
      write_vtu(out + "/" + name, model.space, model.mesh, fields);
      frames.emplace_back(step * dt, name);
    }
  }
  write_pvd(out + "/series.pvd", frames);
  std::printf("untwisted to %.3f deg after %.1f s (at most %.3f deg over the last %.1f s); frames in %s/series.pvd\n",
              angle, steps * dt, largest_late, last * dt, out.c_str());
  // Untwisted: the oscillation about the rest shape has decayed, read as its
  // largest |angle| over the last 0.2 s (one period), not as one reading.
  // Measured 5.58 deg for the default 180-degree twist (4.06 for 90, 6.29
  // for 360: the bound is for the default, which runs as a test); bound 6.
  return largest_late < 6.0 ? 0 : 1;
}
