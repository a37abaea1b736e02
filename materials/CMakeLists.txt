# Constitutive models: an Eigen-only leaf module (no lib/ header is included
# here). Per element: control-point positions in, element force and tangent
# out; no global indices.
include(GNUInstallDirs)
add_library(bbfem_materials corotation.cpp element_quadrature.cpp neo_hookean.cpp)
add_library(bbfem::materials ALIAS bbfem_materials)
target_include_directories(bbfem_materials PUBLIC
  $<BUILD_INTERFACE:${BBFEM_INCLUDE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(bbfem_materials PUBLIC Eigen3::Eigen)
bbfem_warnings(bbfem_materials)
set_target_properties(bbfem_materials PROPERTIES EXPORT_NAME materials POSITION_INDEPENDENT_CODE ON)
