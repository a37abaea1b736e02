# The core library. Every source of this folder belongs to it; the glob keeps
# the list in one place (CONFIGURE_DEPENDS re-globs when files are added).
file(GLOB BBFEM_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(bbfem ${BBFEM_LIB_SOURCES})
add_library(bbfem::bbfem ALIAS bbfem)
target_include_directories(bbfem PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/bbfem>)
target_link_libraries(bbfem PUBLIC bbfem::materials Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE KLU::KLU)
target_compile_options(bbfem PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
set_target_properties(bbfem PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Surface meshing with CGAL Mesh_3: one translation unit (lib/cgal/, outside
# the glob above), the only one that sees CGAL. It is an object library of its
# own so that CGAL's compile flags (-frounding-math, ...) stay out of the other
# sources; its objects go into bbfem, which links CGAL's libraries (GMP, MPFR)
# without their usage requirements. It takes about a minute and a few GB to
# compile, so it is built at -O2 rather than -O3.
if(BBFEM_WITH_CGAL)
  find_package(CGAL REQUIRED)
  add_library(bbfem_cgal OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/cgal/mesh_3.cpp)
  target_include_directories(bbfem_cgal PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(bbfem_cgal PRIVATE CGAL::CGAL Eigen3::Eigen)
  target_compile_options(bbfem_cgal PRIVATE
    $<$<AND:$<CXX_COMPILER_ID:GNU,Clang>,$<CONFIG:Release,RelWithDebInfo>>:-O2>)
  set_target_properties(bbfem_cgal PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_sources(bbfem PRIVATE $<TARGET_OBJECTS:bbfem_cgal>)
  target_link_libraries(bbfem PRIVATE $<LINK_ONLY:CGAL::CGAL>)
  target_compile_definitions(bbfem PRIVATE BBFEM_HAVE_CGAL)
endif()
