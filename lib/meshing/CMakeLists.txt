target_sources(bbfem_meshing PRIVATE surface_mesher.cpp)

# CGAL Mesh_3 is one translation unit (details/mesh_3.cpp), the only one that
# sees CGAL. It is an object library of its own so that CGAL's compile flags
# (-frounding-math, ...) stay out of the other sources; its objects go into
# bbfem_meshing, which links CGAL's libraries (GMP, MPFR) without their usage
# requirements. It takes about a minute and a few GB to compile, so it is
# built at -O2 rather than -O3.
if(BBFEM_WITH_CGAL)
  find_package(CGAL REQUIRED)
  add_library(bbfem_cgal OBJECT details/mesh_3.cpp)
  target_include_directories(bbfem_cgal PRIVATE ${BBFEM_INCLUDE_DIR})
  target_link_libraries(bbfem_cgal PRIVATE CGAL::CGAL Eigen3::Eigen)
  target_compile_options(bbfem_cgal PRIVATE
    $<$<AND:$<CXX_COMPILER_ID:GNU,Clang>,$<CONFIG:Release,RelWithDebInfo>>:-O2>)
  set_target_properties(bbfem_cgal PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_sources(bbfem_meshing PRIVATE $<TARGET_OBJECTS:bbfem_cgal>)
  target_link_libraries(bbfem_meshing PRIVATE $<LINK_ONLY:CGAL::CGAL>)
  target_compile_definitions(bbfem_meshing PRIVATE BBFEM_HAVE_CGAL)
endif()
