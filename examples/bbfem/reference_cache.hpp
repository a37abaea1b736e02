// The reference trajectory of `bbfem compare`, cached on disk: computed once
// per scene (a tight ARKODE run, checked against IDA) and reused by every
// later compare of a scene with the same solution.
//
// The cache key is a 64-bit FNV-1a hash (util/fnv1a.hpp) of everything that determines the
// solution: the scene's keys other than integrator, output and compare
// (Scene::solution_json, after --set), the bytes of a mesh or surface file,
// and the reference's own settings (table, rtol, atol, atol_velocity). The
// file is binary, versioned and ends with an FNV-1a checksum of everything
// before it; it is written through an AtomicFile. A file that is truncated,
// corrupted, of another version, or of another key is recomputed.
#pragma once

#include <bbfem/scene/scene.hpp>

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace bbfem::cli {

/// What compare needs of the reference: the probe displacements at every
/// output time after t = 0 and the final state, plus how it was obtained.
struct Reference {
  int times = 0, probes = 0;
  std::vector<double> probe_u;  // [time][probe][xyz], times * probes * 3
  Eigen::VectorXd u_final;      // free DOFs at time.end
  double seconds = 0;           // wall time of the reference integration
  std::string description;      // e.g. "arkode ARKODE_ESDIRK436L2SA_6_3_4 rtol=1e-08"
  std::string check_description;  // the independent method it was checked against
  double check_err_probe = 0, check_err_final = 0;  // that method's errors against it
};

/// The cache key of a reference of `scene` computed by the method `reference_settings`
/// describes (every setting that changes its numbers). Reads the mesh file, if any.
std::uint64_t reference_key(const Scene& scene, const std::string& reference_settings);

/// The cache folder: `given` when not empty, else $BBFEM_CACHE_DIR, else
/// $XDG_CACHE_HOME/bbfem, else $HOME/.cache/bbfem; empty when none is known.
std::string reference_cache_dir(const std::string& given);

/// `<dir>/reference-<16 hex digits>.bin`.
std::string reference_cache_path(const std::string& dir, std::uint64_t key);

/// The cached reference in `path` when it exists, is intact and has `key`;
/// otherwise nothing, with a note on `notes` when a file was there but unusable.
std::optional<Reference> load_reference(const std::string& path, std::uint64_t key, std::ostream& notes);

/// Writes the reference atomically (creating the folder). Throws naming the
/// path when it cannot.
void save_reference(const std::string& path, std::uint64_t key, const Reference& reference);

}  // namespace bbfem::cli
