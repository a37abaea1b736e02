#include "scene_setup.hpp"

#include <bbfem/fem/material_regions.hpp>
#include <bbfem/mesh/mesh_io.hpp>
#include <bbfem/mesh/veg_file.hpp>
#include <bbfem/meshing/surface_mesher.hpp>
#include <bbfem/util/timer.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iostream>
#include <optional>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace bbfem::cli {

namespace {
bool is_veg_path(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".veg";
}

// The mesh, and for a .veg file also its materials and sets in `*veg`.
TetMesh read_scene_mesh(const Scene& scene, const std::string& out_dir, std::optional<VegFile>* veg) {
  const MeshSpec& spec = scene.mesh;
  switch (spec.kind) {
    case MeshSpec::Kind::box: return box_mesh(spec.size, spec.cells, spec.origin, spec.split);
    case MeshSpec::Kind::file:
      if (is_veg_path(spec.path)) {
        *veg = read_veg(spec.path);
        return (*veg)->mesh;
      }
      return read_mesh(spec.path);
    case MeshSpec::Kind::surface: break;
  }
  SurfaceMeshOptions options;
  options.cell_size = spec.cell_size;
  options.facet_size = spec.facet_size;
  options.facet_distance = spec.facet_distance;
  options.seed = static_cast<unsigned>(spec.seed);
  const std::string cache_dir =
      out_dir.empty() ? std::string() : (std::filesystem::path(out_dir) / "mesh-cache").string();
  return mesh_surface_cached(spec.path, options, cache_dir, &std::cerr).mesh;
}
void set_initial_state(Problem& p) {
  const InitialSpec& init = p.scene.initial;
  const Model& m = *p.model;
  Vec3 centroid = Vec3::Zero();
  double volume = 0;
  for (int e = 0; e < m.mesh.num_tets(); ++e) {
    Vec3 c = Vec3::Zero();
    for (int v : m.mesh.tets[e]) c += m.mesh.vertices[v] / 4;
    centroid += m.elements[e].geometry.volume * c;
    volume += m.elements[e].geometry.volume;
  }
  centroid /= volume;
  const int nn = m.space.num_control_points();
  Eigen::VectorXd u(3 * nn), v(3 * nn);
  for (int n = 0; n < nn; ++n) {
    const Vec3& X = m.space.rest_positions[n];
    Vec3 x = X;  // the initial position: twisted, then scaled about the centroid
    if (init.twist) {
      const InitialSpec::Twist& tw = *init.twist;
      const double angle = tw.angle_per_length * (X - tw.point).dot(tw.axis);
      x = tw.point + Eigen::AngleAxisd(angle, tw.axis) * (X - tw.point);
    }
    const Vec3 r = X - centroid;
    // Written so that scale 1 and no twist give exactly u = 0.
    u.segment<3>(3 * n) = init.scale.cwiseProduct(x - centroid) - r;
    v.segment<3>(3 * n) = init.angular_velocity ? Vec3(init.angular_velocity->cross(r)) : init.velocity;
  }
  p.u0 = restrict_to_free(m, u);
  p.v0 = restrict_to_free(m, v);
}
}  // namespace

Problem set_up(const Scene& scene, const std::string& out_dir) {
  Timer timer;
  Problem p;
  p.scene = scene;
  std::optional<VegFile> veg;
  TetMesh mesh = read_scene_mesh(scene, out_dir, &veg);
  const std::string mesh_source = scene.mesh.kind == MeshSpec::Kind::file ? scene.mesh.path : scene.source + ": mesh";
  validate_mesh(mesh, mesh_source);
  if (const int dropped = remove_unused_vertices(mesh))
    std::fprintf(stderr, "bbfem: %s: warning: dropped %d vertices that no tetrahedron uses\n", mesh_source.c_str(),
                 dropped);
  // Regions by element: the scene's named sets resolved, then (with
  // mesh.materials "file") the .veg's own regions put first, so that the
  // scene's regions override them.
  MaterialSpec material = scene.material;
  resolve_element_sets(material.regions, veg ? &*veg : nullptr, mesh.num_tets(), scene.source, mesh_source);
  if (veg && scene.mesh.materials == MeshSpec::Materials::file) {
    std::vector<MaterialRegion> regions = veg_material_regions(*veg);
    // The file's materials are part of the scene a checkpoint belongs to,
    // though not of its JSON: a resume after they change must be refused.
    std::string applied = "\nveg regions:";
    char number[32];
    for (const MaterialRegion& r : regions) {
      for (double x : {*r.young, *r.poisson, *r.density}) {
        std::snprintf(number, sizeof number, " %.17g", x);
        applied += number;
      }
      applied += " [";
      for (int e : *r.elements) applied += " " + std::to_string(e);
      applied += "]";
    }
    p.scene.canonical += applied;
    regions.insert(regions.end(), material.regions.begin(), material.regions.end());
    material.regions = std::move(regions);
  } else if (veg && !veg->regions.empty()) {
    std::fprintf(stderr,
                 "note: %s: its %zu material regions are not applied (mesh.materials is \"scene\"); set "
                 "mesh.materials to \"file\" to use them\n",
                 mesh_source.c_str(), veg->regions.size());
  }
  p.scene.material = material;
  p.model = std::make_shared<const Model>(make_model(std::move(mesh), scene.degree, material, scene.fixed, scene.source));

  if (!scene.gravity.isZero()) p.gravity_force = gravity_load(*p.model, scene.gravity);
  if (!scene.loads.empty()) {
    const std::vector<BoundaryFace> faces = boundary_faces(p.model->mesh);
    p.traction_force = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(p.model->space.num_control_points()));
    for (std::size_t k = 0; k < scene.loads.size(); ++k) {
      p.load_forces.push_back(traction_load(*p.model, faces, scene.loads[k], static_cast<int>(k), scene.source));
      p.traction_force += p.load_forces.back();
    }
  }
  for (std::size_t k = 0; k < scene.probes.size(); ++k) {
    const ProbeSpec& probe = scene.probes[k];
    const auto at = locate_point(p.model->mesh, probe.point);
    if (!at) {
      std::ostringstream s;
      s << scene.source << ": probes[" << k << "].point: probe '" << probe.name << "' at ("
        << probe.point.x() << ", " << probe.point.y() << ", " << probe.point.z()
        << ") lies outside the mesh";
      throw std::runtime_error(s.str());
    }
    p.probes.push_back(*at);
  }
  set_initial_state(p);
  p.seconds_setup = timer.seconds();
  return p;
}

Eigen::VectorXd external_load(const Problem& p) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(p.model->num_free());
  if (p.gravity_force.size()) f += restrict_to_free(*p.model, p.gravity_force);
  if (p.traction_force.size()) f += restrict_to_free(*p.model, p.traction_force);
  return f;
}

}  // namespace bbfem::cli

namespace bbfem::cli {

bool loads_vary(const Problem& p) {
  if (p.gravity_force.size() && !p.scene.gravity_scale.is_constant()) return true;
  for (const LoadSpec& l : p.scene.loads)
    if (!l.scale.is_constant()) return true;
  return false;
}

std::vector<TimedLoad> timed_loads(const Problem& p) {
  const bool scaled = p.scene.gravity_scale.points().front()[1] != 1 ||
                      std::any_of(p.scene.loads.begin(), p.scene.loads.end(),
                                  [](const LoadSpec& l) { return l.scale.points().front()[1] != 1; });
  if (!loads_vary(p) && !scaled) return {TimedLoad{external_load(p), TimeFunction()}};
  std::vector<TimedLoad> loads;
  if (p.gravity_force.size()) loads.push_back({restrict_to_free(*p.model, p.gravity_force), p.scene.gravity_scale});
  for (std::size_t k = 0; k < p.load_forces.size(); ++k)
    loads.push_back({restrict_to_free(*p.model, p.load_forces[k]), p.scene.loads[k].scale});
  if (loads.empty()) loads.push_back({Eigen::VectorXd::Zero(p.model->num_free()), TimeFunction()});
  return loads;
}

Eigen::VectorXd external_load_full(const Problem& p, double t) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(p.model->space.num_control_points()));
  if (p.gravity_force.size()) f += p.scene.gravity_scale.value(t) * p.gravity_force;
  for (std::size_t k = 0; k < p.load_forces.size(); ++k) f += p.scene.loads[k].scale.value(t) * p.load_forces[k];
  return f;
}

}  // namespace bbfem::cli
