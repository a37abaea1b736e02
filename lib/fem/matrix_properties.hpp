// What a linear solver may know of a model's effective matrices: symmetry,
// the rigid-body modes (the near-null space of the stiffness, for algebraic
// multigrid) and which displacement component each free DOF carries.
#pragma once

#include <bbfem/fem/model.hpp>
#include <bbfem/linalg/linear_solver.hpp>

namespace bbfem {

/// MatrixProperties of the model's free-DOF matrices: `symmetric` as given;
/// near_null_space the 6 rigid modes restricted to the free DOFs (columns:
/// the translations x, y, z, then the rotations about x, y, z through the
/// rest centroid, each of unit 2-norm); dof_component filled only when
/// some node is partially clamped (otherwise the free DOFs interleave x,
/// y, z per node, lib/fem/dof_map.hpp).
MatrixProperties matrix_properties(const Model& model, bool symmetric);

}  // namespace bbfem
