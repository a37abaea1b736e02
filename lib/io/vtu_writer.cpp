#include <bbfem/io/vtu_writer.hpp>
#include <bbfem/util/error.hpp>

#include <bbfem/io/atomic_file.hpp>

#include <cmath>
#include <filesystem>
#include <ostream>
#include <stdexcept>

namespace bbfem {

namespace fs = std::filesystem;

namespace {

void check_space(const BBSpace& space, const TetMesh& mesh, const std::string& path) {
  const int nv = mesh.num_vertices();
  const std::size_t expected_cp =
      static_cast<std::size_t>(nv) + (space.degree == 2 ? space.edges.size() : 0);
  if ((space.degree != 1 && space.degree != 2) ||
      space.nodes_per_element != (space.degree == 1 ? 4 : 10) ||
      space.num_elements() != mesh.num_tets() || space.rest_positions.size() != expected_cp)
    throw InputError("write_vtu: " + path + ": the BB space does not match the mesh");
}

void check_vector(const char* name, std::size_t size, std::size_t expected,
                  const std::string& path) {
  if (size != 0 && size != expected)
    throw InputError("write_vtu: " + path + ": " + name + " has " +
                                std::to_string(size) + " entries, expected " +
                                std::to_string(expected));
}

void check_finite(const char* name, const double* v, std::size_t n, int per_item,
                  const char* item, const std::string& path) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i]))
      throw Error(path + ": " + name + " has a non-finite value at " + item + " " +
                               std::to_string(i / per_item));
}

/// Writes n values, `per_line` to a line, each preceded by the indent.
template <class Get>
void write_values(std::ostream& os, std::size_t n, std::size_t per_line, Get get) {
  for (std::size_t i = 0; i < n; ++i) {
    os << (i % per_line == 0 ? "          " : " ") << get(i);
    if (i % per_line == per_line - 1 || i + 1 == n) os << '\n';
  }
}

void write_vector3(std::ostream& os, const char* name, const Eigen::VectorXd& v) {
  os << "        <DataArray type=\"Float64\" Name=\"" << name
     << "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  write_values(os, static_cast<std::size_t>(v.size()), 3, [&](std::size_t i) { return v[i]; });
  os << "        </DataArray>\n";
}

void write_array(std::ostream& os, const VtuFields::Array& a) {
  os << "        <DataArray type=\"Float64\" Name=\"" << a.name << "\" NumberOfComponents=\"" << a.components
     << "\" format=\"ascii\">\n";
  write_values(os, a.values.size(), a.components == 1 ? 6 : a.components, [&](std::size_t i) { return a.values[i]; });
  os << "        </DataArray>\n";
}

void check_arrays(const std::vector<VtuFields::Array>& arrays, std::size_t items, const char* item,
                  const std::string& path) {
  for (const VtuFields::Array& a : arrays) {
    if (a.components < 1 || a.values.size() != items * static_cast<std::size_t>(a.components))
      throw InputError("write_vtu: " + path + ": " + a.name + " has " + std::to_string(a.values.size()) +
                       " values, expected " + std::to_string(a.components) + " per " + item + " of " +
                       std::to_string(items));
    check_finite(a.name.c_str(), a.values.data(), a.values.size(), a.components, item, path);
  }
}

std::string xml_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

Eigen::VectorXd bb_to_lagrange_nodes(const BBSpace& space, const Eigen::VectorXd& coeffs) {
  const int ncp = space.num_control_points();
  if (coeffs.size() != 3 * static_cast<Eigen::Index>(ncp))
    throw InputError("bb_to_lagrange_nodes: " + std::to_string(coeffs.size()) +
                                " coefficients, expected 3 x " + std::to_string(ncp));
  Eigen::VectorXd out = coeffs;
  if (space.degree == 1) return out;
  const int nv = ncp - static_cast<int>(space.edges.size());
  for (std::size_t k = 0; k < space.edges.size(); ++k) {
    const auto& ed = space.edges[k];
    const Eigen::Index m = 3 * (nv + static_cast<Eigen::Index>(k));
    out.segment<3>(m) = 0.25 * (coeffs.segment<3>(3 * ed[0]) + coeffs.segment<3>(3 * ed[1])) +
                        0.5 * coeffs.segment<3>(m);
  }
  return out;
}

void write_vtu(const std::string& path, const BBSpace& space, const TetMesh& mesh,
               const VtuFields& fields) {
  check_space(space, mesh, path);
  const int ncp = space.num_control_points();
  const int ne = space.num_elements();
  const int npe = space.nodes_per_element;
  check_vector("displacement", static_cast<std::size_t>(fields.displacement.size()), 3 * ncp, path);
  check_vector("velocity", static_cast<std::size_t>(fields.velocity.size()), 3 * ncp, path);
  check_vector("det_F", fields.det_F.size(), ne, path);
  check_vector("inverted", fields.inverted.size(), ne, path);
  check_finite("displacement", fields.displacement.data(), fields.displacement.size(), 3,
               "control point", path);
  check_finite("velocity", fields.velocity.data(), fields.velocity.size(), 3, "control point",
               path);
  check_finite("det_F", fields.det_F.data(), fields.det_F.size(), 1, "element", path);
  check_arrays(fields.point_arrays, static_cast<std::size_t>(ncp), "point", path);
  check_arrays(fields.cell_arrays, static_cast<std::size_t>(ne), "element", path);

  Eigen::VectorXd points(3 * static_cast<Eigen::Index>(ncp));
  for (int i = 0; i < ncp; ++i) points.segment<3>(3 * i) = space.rest_positions[i];
  Eigen::VectorXd displacement, velocity;
  if (fields.displacement.size() > 0) {
    displacement = bb_to_lagrange_nodes(space, fields.displacement);
    points += displacement;
  }
  if (fields.velocity.size() > 0) velocity = bb_to_lagrange_nodes(space, fields.velocity);

  AtomicFile file(path);
  std::ostream& os = file.stream();
  os.precision(17);  // default float format: %.17g, round-trips doubles
  os << "<?xml version=\"1.0\"?>\n"
        "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
        "  <UnstructuredGrid>\n"
     << "    <Piece NumberOfPoints=\"" << ncp << "\" NumberOfCells=\"" << ne << "\">\n";

  os << "      <Points>\n";
  write_vector3(os, "Points", points);
  os << "      </Points>\n";

  os << "      <Cells>\n"
        "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  write_values(os, static_cast<std::size_t>(ne) * npe, npe, [&](std::size_t i) {
    const std::size_t e = i / npe, local = i % npe;
    return space.element_nodes[e * npe + (npe == 10 ? kVtkQuadraticTetFromBB[local] : local)];
  });
  os << "        </DataArray>\n"
        "        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  write_values(os, static_cast<std::size_t>(ne), 10,
               [&](std::size_t e) { return static_cast<long long>((e + 1) * npe); });
  os << "        </DataArray>\n"
        "        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  const int type = space.degree == 2 ? kVtkQuadraticTetra : kVtkTetra;
  write_values(os, static_cast<std::size_t>(ne), 20, [&](std::size_t) { return type; });
  os << "        </DataArray>\n"
        "      </Cells>\n";

  if (displacement.size() > 0 || velocity.size() > 0 || !fields.point_arrays.empty()) {
    os << "      <PointData" << (displacement.size() > 0 ? " Vectors=\"displacement\"" : "")
       << ">\n";
    if (displacement.size() > 0) write_vector3(os, "displacement", displacement);
    if (velocity.size() > 0) write_vector3(os, "velocity", velocity);
    for (const VtuFields::Array& a : fields.point_arrays) write_array(os, a);
    os << "      </PointData>\n";
  }
  if (!fields.det_F.empty() || !fields.inverted.empty() || !fields.cell_arrays.empty()) {
    os << "      <CellData" << (!fields.det_F.empty() ? " Scalars=\"det_F\"" : "") << ">\n";
    if (!fields.det_F.empty()) {
      os << "        <DataArray type=\"Float64\" Name=\"det_F\" format=\"ascii\">\n";
      write_values(os, fields.det_F.size(), 6, [&](std::size_t e) { return fields.det_F[e]; });
      os << "        </DataArray>\n";
    }
    if (!fields.inverted.empty()) {
      os << "        <DataArray type=\"Int32\" Name=\"inverted\" format=\"ascii\">\n";
      write_values(os, fields.inverted.size(), 20,
                   [&](std::size_t e) { return fields.inverted[e]; });
      os << "        </DataArray>\n";
    }
    for (const VtuFields::Array& a : fields.cell_arrays) write_array(os, a);
    os << "      </CellData>\n";
  }
  os << "    </Piece>\n"
        "  </UnstructuredGrid>\n"
        "</VTKFile>\n";
  file.commit();
}

void write_pvd(const std::string& path,
               const std::vector<std::pair<double, std::string>>& frames) {
  for (std::size_t k = 0; k < frames.size(); ++k)
    if (!std::isfinite(frames[k].first))
      throw Error(path + ": frame " + std::to_string(k) + " has a non-finite time");
  AtomicFile file(path);
  std::ostream& os = file.stream();
  os.precision(17);
  os << "<?xml version=\"1.0\"?>\n"
        "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
        "  <Collection>\n";
  fs::path folder;
  for (const auto& [t, name] : frames) {
    fs::path f(name);
    if (f.is_absolute()) {
      if (folder.empty()) folder = fs::absolute(fs::path(path)).parent_path();
      const fs::path rel = f.lexically_relative(folder);
      if (!rel.empty()) f = rel;
    }
    os << "    <DataSet timestep=\"" << t << "\" group=\"\" part=\"0\" file=\""
       << xml_escape(f.generic_string()) << "\"/>\n";
  }
  os << "  </Collection>\n"
        "</VTKFile>\n";
  file.commit();
}

}  // namespace bbfem
