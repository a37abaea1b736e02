// Material regions by element: a VegaFEM .veg file's regions (a material
// per element set) as MaterialRegions, and the scene's regions that name an
// element set resolved against the file's sets.
#pragma once

#include <bbfem/fem/model_spec.hpp>
#include <bbfem/mesh/veg_file.hpp>

#include <string>
#include <vector>

namespace bbfem {

/// The file's regions, in file order, each as a MaterialRegion by element
/// with all three parameters of its material (density, E, nu).
std::vector<MaterialRegion> veg_material_regions(const VegFile& veg);

/// Checks the element regions of `regions` before make_model, with messages
/// that name the scene's key (`<source>: material.regions[k].elements: ...`):
/// a region's `element_set` is looked up in `veg`'s sets and its elements
/// copied into `elements` (an error when `veg` is null, i.e. the mesh is no
/// .veg file, or has no such set, listing the sets it has); element indices
/// must lie in [0, num_tets). `mesh_source` names the mesh file in messages.
void resolve_element_sets(std::vector<MaterialRegion>& regions, const VegFile* veg, int num_tets,
                          const std::string& source, const std::string& mesh_source);

}  // namespace bbfem
