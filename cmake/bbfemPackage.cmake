# Install and export, pay for what you use: one export set per component,
# so that find_package(bbfem) reads the core alone and
# find_package(bbfem COMPONENTS integrators meshing scene) adds only what is
# asked for, with the dependencies of those parts and no others.
#
#   component    targets                          export file
#   core         bbfem::bbfem bbfem::materials    bbfemCoreTargets.cmake
#   integrators  bbfem::integrators               bbfemIntegratorsTargets.cmake
#   meshing      bbfem::meshing                   bbfemMeshingTargets.cmake
#   scene        bbfem::scene                     bbfemSceneTargets.cmake
#
# Each component's headers, libraries and export file go into the install
# component of the same name (`cmake --install build --component core`).
# Included from the top-level CMakeLists.txt after every target exists.
include(CMakePackageConfigHelpers)

set(BBFEM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/bbfem)
set(BBFEM_COMPONENTS core integrators meshing scene)
set(BBFEM_core_TARGETS bbfem bbfem_materials)
set(BBFEM_core_HEADERS lib/bb lib/mesh lib/fem lib/linalg lib/io lib/util materials)
set(BBFEM_core_EXPORT Core)
set(BBFEM_integrators_TARGETS bbfem_integrators)
set(BBFEM_integrators_HEADERS integrators)
set(BBFEM_integrators_EXPORT Integrators)
set(BBFEM_meshing_TARGETS bbfem_meshing)
set(BBFEM_meshing_HEADERS lib/meshing)
set(BBFEM_meshing_EXPORT Meshing)
set(BBFEM_scene_TARGETS bbfem_scene)
set(BBFEM_scene_HEADERS lib/scene)
set(BBFEM_scene_EXPORT Scene)

# The packages a component's exported targets name, read from their link
# interfaces. A static library carries its private dependencies as
# link-only ones (KLU, CHOLMOD, HYPRE and OpenMP for the core, SUNDIALS for the integrators, CGAL for
# meshing built with it), so those must be found by a consumer too; a shared
# one does not. Header-only dependencies linked as
# $<BUILD_INTERFACE:...> (nlohmann_json in the scene) are not exported. A
# package this function does not know stops the configure, so that a new
# dependency cannot be left out of the package configuration.
function(bbfem_exported_dependencies out)
  set(deps)
  foreach(target ${ARGN})
    get_target_property(libs ${target} INTERFACE_LINK_LIBRARIES)
    if(NOT libs)
      continue()
    endif()
    string(REGEX REPLACE "\\$<BUILD_INTERFACE:[^>]*>" "" libs "${libs}")
    string(REGEX MATCHALL "[A-Za-z0-9_]+::" namespaces "${libs}")
    foreach(namespace ${namespaces})
      string(REPLACE "::" "" package ${namespace})
      if(package STREQUAL "bbfem")
        continue()
      elseif(NOT package MATCHES "^(Eigen3|KLU|CHOLMOD|HYPRE|OpenMP|SUNDIALS|CGAL|nlohmann_json)$")
        message(FATAL_ERROR "${target} exports a dependency on ${package}:: targets: add "
          "${package} to bbfem_exported_dependencies and to cmake/bbfemConfig.cmake.in")
      endif()
      list(APPEND deps ${package})
    endforeach()
  endforeach()
  list(REMOVE_DUPLICATES deps)
  set(${out} "${deps}" PARENT_SCOPE)
endfunction()

set(BBFEM_LIBRARY_TARGETS)
foreach(component ${BBFEM_COMPONENTS})
  list(APPEND BBFEM_LIBRARY_TARGETS ${BBFEM_${component}_TARGETS})
endforeach()
# Shared builds (BUILD_SHARED_LIBS=ON) give versioned libraries,
# libbbfem.so.0.1.0 with SONAME libbbfem.so.0; SOVERSION is raised with
# each release that breaks the ABI. Static builds (the default) ignore both.
set_target_properties(${BBFEM_LIBRARY_TARGETS} PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION 0)
# Installed, each library finds the ones it links beside itself, and the
# program finds them in ../lib.
if(BUILD_SHARED_LIBS)
  set_target_properties(${BBFEM_LIBRARY_TARGETS} PROPERTIES INSTALL_RPATH "$ORIGIN")
  if(TARGET bbfem_cli)
    set_target_properties(bbfem_cli PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
  endif()
endif()

foreach(component ${BBFEM_COMPONENTS})
  set(export bbfem${BBFEM_${component}_EXPORT}Targets)
  install(TARGETS ${BBFEM_${component}_TARGETS} EXPORT ${export} COMPONENT ${component}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT ${export} NAMESPACE bbfem:: DESTINATION ${BBFEM_CMAKE_DIR} COMPONENT ${component})
  install(DIRECTORY ${BBFEM_${component}_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/bbfem
    COMPONENT ${component} FILES_MATCHING PATTERN "*.hpp" PATTERN details EXCLUDE)
  bbfem_exported_dependencies(BBFEM_${component}_DEPENDENCIES ${BBFEM_${component}_TARGETS})
  string(REPLACE ";" " " BBFEM_${component}_DEPENDENCY_LIST "${BBFEM_${component}_DEPENDENCIES}")
  if(NOT BBFEM_${component}_DEPENDENCY_LIST)
    set(BBFEM_${component}_DEPENDENCY_LIST "(none)")
  endif()
endforeach()
install(FILES lib/bbfem.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/bbfem COMPONENT core)

if(BUILD_SHARED_LIBS)
  set(BBFEM_LIBRARY_KIND shared)
else()
  set(BBFEM_LIBRARY_KIND static)
endif()
configure_package_config_file(cmake/bbfemConfig.cmake.in ${PROJECT_BINARY_DIR}/bbfemConfig.cmake
  INSTALL_DESTINATION ${BBFEM_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/bbfemConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/bbfemConfig.cmake ${PROJECT_BINARY_DIR}/bbfemConfigVersion.cmake
  cmake/FindKLU.cmake cmake/FindCHOLMOD.cmake cmake/FindHYPRE.cmake DESTINATION ${BBFEM_CMAKE_DIR} COMPONENT core)
