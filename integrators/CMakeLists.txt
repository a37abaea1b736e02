# Time integrators: fixed-step implicit Euler here, SUNDIALS adapters later.
# The only module that may include SUNDIALS headers.
file(GLOB BBFEM_INTEGRATOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(bbfem_integrators ${BBFEM_INTEGRATOR_SOURCES})
add_library(bbfem::integrators ALIAS bbfem_integrators)
set_target_properties(bbfem_integrators PROPERTIES EXPORT_NAME integrators POSITION_INDEPENDENT_CODE ON)
target_include_directories(bbfem_integrators PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/bbfem>)
target_link_libraries(bbfem_integrators PUBLIC bbfem::bbfem)
target_compile_options(bbfem_integrators PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
