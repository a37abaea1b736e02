// Builds a clamped P2 box model with the core alone and prints its number of
// free DOFs: 3 per control point off the clamped face x = 0.
#include <bbfem/bbfem.hpp>

#include <cstdio>

int main() {
  bbfem::MaterialSpec material;
  bbfem::FixedSpec clamp;
  clamp.box = {Eigen::Vector3d(-1e-9, -1, -1), Eigen::Vector3d(1e-9, 1, 1)};
  const bbfem::Model model =
      bbfem::make_model(bbfem::box_mesh(Eigen::Vector3d(1, 0.1, 0.1), {4, 1, 1}), 2, material, {clamp});
  std::printf("num_free %d\n", model.num_free());
  return 0;
}
