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
