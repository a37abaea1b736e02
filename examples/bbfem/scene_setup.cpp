#include "scene_setup.hpp"

#include "mesh_io.hpp"
#include "timer.hpp"

#include <sstream>
#include <stdexcept>

namespace bbfem::cli {

namespace {
TetMesh read_scene_mesh(const Scene& scene) {
  const MeshSpec& spec = scene.mesh;
  switch (spec.kind) {
    case MeshSpec::Kind::box: return box_mesh(spec.size, spec.cells, spec.origin);
    case MeshSpec::Kind::file: return read_mesh(spec.path);
    case MeshSpec::Kind::surface: break;
  }
  throw std::runtime_error(scene.source + ": mesh.surface: surface meshing is not supported yet");
}
}  // namespace

Problem set_up(const Scene& scene) {
  Timer timer;
  Problem p;
  p.scene = scene;
  TetMesh mesh = read_scene_mesh(scene);
  validate_mesh(mesh, scene.mesh.kind == MeshSpec::Kind::file ? scene.mesh.path : scene.source + ": mesh");
  p.model = make_model(std::move(mesh), scene.degree, scene.material, scene.fixed, scene.source);

  if (!scene.gravity.isZero()) p.gravity_force = gravity_load(p.model, scene.gravity);
  if (!scene.loads.empty()) {
    const std::vector<BoundaryFace> faces = boundary_faces(p.model.mesh);
    p.traction_force = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(p.model.space.num_control_points()));
    for (std::size_t k = 0; k < scene.loads.size(); ++k)
      p.traction_force += traction_load(p.model, faces, scene.loads[k], static_cast<int>(k), scene.source);
  }
  for (std::size_t k = 0; k < scene.probes.size(); ++k) {
    const ProbeSpec& probe = scene.probes[k];
    const auto at = locate_point(p.model.mesh, probe.point);
    if (!at) {
      std::ostringstream s;
      s << scene.source << ": probes[" << k << "].point: probe '" << probe.name << "' at ("
        << probe.point.x() << ", " << probe.point.y() << ", " << probe.point.z()
        << ") lies outside the mesh";
      throw std::runtime_error(s.str());
    }
    p.probes.push_back(*at);
  }
  p.seconds_setup = timer.seconds();
  return p;
}

Eigen::VectorXd external_load(const Problem& p) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(p.model.num_free());
  if (p.gravity_force.size()) f += restrict_to_free(p.model, p.gravity_force);
  if (p.traction_force.size()) f += restrict_to_free(p.model, p.traction_force);
  return f;
}

}  // namespace bbfem::cli
