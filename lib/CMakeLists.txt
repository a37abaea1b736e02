# The C++ library, one folder per concern. Headers are included from the
# package root, `<bbfem/<topic>/x.hpp>`, in the tree (through the link farm
# ${BBFEM_INCLUDE_DIR}/bbfem, made by the top-level CMakeLists.txt) and after
# install; `details/` folders hold internals that are not installed.
#
#   bbfem          the core: bb/ mesh/ fem/ linalg/ io/ util/ (Eigen, KLU, CHOLMOD)
#   bbfem_scene    scene/: the JSON scene file onto plain C++ values
#   bbfem_meshing  meshing/: surface meshes to tet meshes (CGAL Mesh_3 when
#                  BBFEM_WITH_CGAL, else a clear error at run time)
add_library(bbfem)
add_library(bbfem::bbfem ALIAS bbfem)
target_include_directories(bbfem PUBLIC
  $<BUILD_INTERFACE:${BBFEM_INCLUDE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(bbfem PUBLIC bbfem::materials Eigen3::Eigen PRIVATE KLU::KLU CHOLMOD::CHOLMOD)
bbfem_warnings(bbfem)
set_target_properties(bbfem PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(BBFEM_WITH_HYPRE)
  target_link_libraries(bbfem PRIVATE HYPRE::HYPRE)
  target_compile_definitions(bbfem PRIVATE BBFEM_HAVE_HYPRE=1)
endif()
# OpenMP for the element loops (lib/util/parallel.hpp). Eigen's own OpenMP
# (parallel dense products) stays off, as in every target built without
# OpenMP: the same Eigen code everywhere, and no nested parallelism.
if(BBFEM_WITH_OPENMP AND OpenMP_CXX_FOUND)
  target_link_libraries(bbfem PRIVATE OpenMP::OpenMP_CXX)
  target_compile_definitions(bbfem PRIVATE EIGEN_DONT_PARALLELIZE)
else()
  # The `#pragma omp` lines are then plain serial loops.
  target_compile_options(bbfem PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wno-unknown-pragmas>)
endif()
foreach(topic bb mesh fem linalg io util)
  add_subdirectory(${topic})
endforeach()

add_library(bbfem_scene)
add_library(bbfem::scene ALIAS bbfem_scene)
set_target_properties(bbfem_scene PROPERTIES EXPORT_NAME scene POSITION_INDEPENDENT_CODE ON)
# nlohmann_json is header-only and used by scene.cpp alone: linked for the
# build only, so the exported (static) bbfem::scene does not name it and
# find_package(bbfem COMPONENTS scene) does not need it.
target_link_libraries(bbfem_scene PUBLIC bbfem::bbfem PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
bbfem_warnings(bbfem_scene)
add_subdirectory(scene)

add_library(bbfem_meshing)
add_library(bbfem::meshing ALIAS bbfem_meshing)
set_target_properties(bbfem_meshing PROPERTIES EXPORT_NAME meshing POSITION_INDEPENDENT_CODE ON)
target_link_libraries(bbfem_meshing PUBLIC bbfem::bbfem)
bbfem_warnings(bbfem_meshing)
add_subdirectory(meshing)
