# Time integrators: fixed-step implicit Euler and the SUNDIALS adapters (IDA,
# ARKODE ARKStep). The only module that may include SUNDIALS headers.
#
# SUNDIALS is linked PRIVATE; for a static bbfem_integrators the exported
# targets still name SUNDIALS:: targets (as link-only dependencies), so the
# package config must find_dependency(SUNDIALS).
find_package(SUNDIALS 6.4 REQUIRED)
file(GLOB BBFEM_INTEGRATOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/details/*.cpp)
add_library(bbfem_integrators ${BBFEM_INTEGRATOR_SOURCES})
add_library(bbfem::integrators ALIAS bbfem_integrators)
set_target_properties(bbfem_integrators PROPERTIES EXPORT_NAME integrators POSITION_INDEPENDENT_CODE ON)
target_link_libraries(bbfem_integrators PUBLIC bbfem::bbfem PRIVATE
  SUNDIALS::ida SUNDIALS::arkode SUNDIALS::nvecserial SUNDIALS::sunmatrixsparse
  SUNDIALS::sunlinsolklu SUNDIALS::sunnonlinsolnewton)
bbfem_warnings(bbfem_integrators)
