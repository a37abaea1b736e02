// The bodies of the libFuzzer targets, shared with tests/test_fuzz_corpus.cpp
// (which replays fuzz/corpus/*/ in the normal test build).
//
// Each one feeds the bytes to a reader's istream entry point. A reader may
// only return a mesh or throw std::runtime_error with a one-line message
// "<source>:<line>: ..."; a mesh it returns must survive the writers: written
// as medit and as .vtu and read back, it is the same to the last bit. Any
// other outcome throws std::logic_error (or crashes), which libFuzzer
// reports as a crash and the corpus test as a failure.
#pragma once

#include <bbfem/mesh/mesh_io.hpp>
#include <bbfem/mesh/veg_file.hpp>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace bbfem::fuzz {

/// The byte that splits a TetGen input into its .node and .ele parts (the
/// ASCII record separator); without it, all is .node and the .ele is empty.
constexpr char kTetgenSeparator = '\x1e';

enum class Outcome { mesh, rejected };

inline void check_message(const std::runtime_error& error, const std::vector<std::string>& sources) {
  const std::string message = error.what();
  if (message.find('\n') != std::string::npos)
    throw std::logic_error("message of more than one line: " + message);
  for (const std::string& source : sources) {
    const std::string prefix = source + ":";
    if (message.compare(0, prefix.size(), prefix) != 0) continue;
    std::size_t i = prefix.size();
    const std::size_t digits = i;
    while (i < message.size() && message[i] >= '0' && message[i] <= '9') ++i;
    if (i > digits && message.compare(i, 2, ": ") == 0) return;
  }
  throw std::logic_error("message not of the form '<source>:<line>: ...': " + message);
}

inline void expect_same(const TetMesh& a, const TetMesh& b, const char* how) {
  bool same = a.vertices.size() == b.vertices.size() && a.tets == b.tets;
  for (std::size_t i = 0; same && i < a.vertices.size(); ++i)
    same = std::memcmp(a.vertices[i].data(), b.vertices[i].data(), 3 * sizeof(double)) == 0;
  if (!same) throw std::logic_error(std::string("the mesh changed when written and read back as ") + how);
}

inline void check_round_trips(const TetMesh& mesh) {
  std::vector<std::string> warnings;
  std::ostringstream medit;
  write_medit(mesh, medit);
  std::istringstream medit_in(medit.str());
  expect_same(mesh, read_medit(medit_in, "round-trip.mesh"), "medit");
  std::ostringstream vtu;
  write_vtu_mesh(mesh, vtu);
  std::istringstream vtu_in(vtu.str());
  expect_same(mesh, read_vtu_mesh(vtu_in, "round-trip.vtu", &warnings), ".vtu");
  if (!warnings.empty()) throw std::logic_error("warnings reading a written .vtu: " + warnings[0]);
}

template <class Read>
Outcome run(const std::vector<std::string>& sources, Read&& read) {
  TetMesh mesh;
  try {
    mesh = read();
  } catch (const std::runtime_error& error) {
    check_message(error, sources);
    return Outcome::rejected;
  }
  check_round_trips(mesh);
  return Outcome::mesh;
}

inline std::string bytes(const std::uint8_t* data, std::size_t size) {
  return size ? std::string(reinterpret_cast<const char*>(data), size) : std::string();
}

inline Outcome run_medit(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(bytes(data, size));
  return run({"fuzz.mesh"}, [&] { return read_medit(in, "fuzz.mesh"); });
}

inline Outcome run_gmsh(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(bytes(data, size));
  std::vector<std::string> warnings;
  return run({"fuzz.msh"}, [&] { return read_gmsh(in, "fuzz.msh", &warnings); });
}

inline Outcome run_tetgen(const std::uint8_t* data, std::size_t size) {
  const std::string all = bytes(data, size);
  const std::size_t split = all.find(kTetgenSeparator);
  std::istringstream node(all.substr(0, split));
  std::istringstream ele(split == std::string::npos ? std::string() : all.substr(split + 1));
  std::vector<std::string> warnings;
  return run({"fuzz.node", "fuzz.ele"},
             [&] { return read_tetgen(node, ele, "fuzz.node", "fuzz.ele", &warnings); });
}

inline Outcome run_vtu(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(bytes(data, size));
  std::vector<std::string> warnings;
  return run({"fuzz.vtu"}, [&] { return read_vtu_mesh(in, "fuzz.vtu", &warnings); });
}

/// The .veg reader, with what it promises of the rest of the file: every
/// set holds ascending, distinct, in-range element indices and every region
/// names a set and a material of the file. *INCLUDE paths resolve against a
/// folder that does not exist, so an include is a clean rejection.
inline Outcome run_veg(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(bytes(data, size));
  std::vector<std::string> warnings;
  VegFile file;
  const Outcome outcome = run({"fuzz.veg"}, [&] {
    file = read_veg(in, "fuzz.veg", "/nonexistent/bbfem-fuzz", &warnings);
    return file.mesh;
  });
  if (outcome == Outcome::rejected) return outcome;
  const int tets = static_cast<int>(file.mesh.tets.size());
  for (const VegElementSet& set : file.sets)
    for (std::size_t i = 0; i < set.elements.size(); ++i) {
      const int e = set.elements[i];
      if (e < 0 || e >= tets || (i > 0 && e <= set.elements[i - 1]))
        throw std::logic_error("set '" + set.name + "' holds an element out of range or out of order");
    }
  for (const VegRegion& region : file.regions)
    if (!file.find_set(region.set) || !file.find_material(region.material))
      throw std::logic_error("a region names a set or material the file does not define");
  return outcome;
}

}  // namespace bbfem::fuzz
