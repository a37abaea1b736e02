// Test helpers on models: the same mesh and parameters with another
// material choice.
#pragma once

#include <bbfem/fem/model.hpp>

namespace bbfem::testing {

/// A copy of the model whose material is `kind` (with the given corotation
/// force and inversion threshold); element parameters stay as they are.
inline Model with_material(Model m, MaterialSpec::Model kind, CorotationForce force = CorotationForce::consistent,
                           double inversion_threshold = 0.0) {
  m.material.model = kind;
  m.material.corotation = force;
  m.material.inversion_threshold = inversion_threshold;
  return m;
}

}  // namespace bbfem::testing
