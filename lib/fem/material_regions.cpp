#include <bbfem/fem/material_regions.hpp>

#include <bbfem/util/error.hpp>

namespace bbfem {

std::vector<MaterialRegion> veg_material_regions(const VegFile& veg) {
  std::vector<MaterialRegion> out;
  for (const VegRegion& r : veg.regions) {
    // read_veg resolves every region's names.
    const VegElementSet* set = veg.find_set(r.set);
    const VegMaterial* material = veg.find_material(r.material);
    if (!set || !material) throw InputError("veg_material_regions: region " + r.set + ", " + r.material + " does not resolve");
    MaterialRegion region;
    region.elements = set->elements;
    region.young = material->young;
    region.poisson = material->poisson;
    region.density = material->density;
    out.push_back(region);
  }
  return out;
}

void resolve_element_sets(std::vector<MaterialRegion>& regions, const VegFile* veg, int num_tets,
                          const std::string& source, const std::string& mesh_source) {
  for (std::size_t k = 0; k < regions.size(); ++k) {
    MaterialRegion& r = regions[k];
    const std::string key = source + ": material.regions[" + std::to_string(k) + "].elements";
    if (!r.element_set.empty()) {
      if (!veg)
        throw InputError(key + ": element set '" + r.element_set + "' needs a .veg mesh file, and " + mesh_source +
                         " is none; give element indices instead");
      const VegElementSet* set = veg->find_set(r.element_set);
      if (!set) {
        std::string names;
        for (const VegElementSet& s : veg->sets) names += (names.empty() ? "" : ", ") + s.name;
        throw InputError(key + ": " + mesh_source + " has no element set '" + r.element_set + "' (its sets: " +
                         names + ")");
      }
      r.elements = set->elements;
    }
    if (!r.elements) continue;
    for (std::size_t i = 0; i < r.elements->size(); ++i) {
      const int e = (*r.elements)[i];
      if (e < 0 || e >= num_tets)
        throw InputError(key + "[" + std::to_string(i) + "]: element " + std::to_string(e) + " is out of range [0, " +
                         std::to_string(num_tets - 1) + "] (" + mesh_source + " has " + std::to_string(num_tets) +
                         " elements)");
    }
  }
}

}  // namespace bbfem
