#include <bbfem/fem/dof_map.hpp>
#include <bbfem/util/error.hpp>

#include <stdexcept>

namespace bbfem {

DofMap make_dof_map(int num_nodes, const std::vector<bool>& clamped) {
  if (clamped.size() != 3 * static_cast<std::size_t>(num_nodes))
    throw InputError("make_dof_map: clamped must have 3 entries per node");
  DofMap map;
  map.free_index.resize(clamped.size());
  for (std::size_t i = 0; i < clamped.size(); ++i)
    map.free_index[i] = clamped[i] ? -1 : map.num_free++;
  return map;
}

}  // namespace bbfem
