cmake_minimum_required(VERSION 3.25)
project(bbfem VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BBFEM_WITH_CGAL "Build surface meshing with CGAL Mesh_3 (slow to compile)" ON)

set(BBFEM_TOP_LEVEL OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(BBFEM_TOP_LEVEL ON)
endif()
option(BBFEM_BUILD_TESTS "Build the tests" ${BBFEM_TOP_LEVEL})
option(BBFEM_BUILD_EXAMPLES "Build the bbfem program and examples" ${BBFEM_TOP_LEVEL})
option(BBFEM_BUILD_BENCHMARKS "Build the benchmarks" ${BBFEM_TOP_LEVEL})

if(BBFEM_TOP_LEVEL)
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(KLU REQUIRED)

add_subdirectory(materials)
add_subdirectory(lib)
add_subdirectory(integrators)
option(BBFEM_BUILD_FUZZERS "libFuzzer targets (clang only)" OFF)
if(BBFEM_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

if(BBFEM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()
if(BBFEM_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(BBFEM_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(BBFEM_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS bbfem bbfem_materials bbfem_integrators EXPORT bbfemTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY lib/ materials/ integrators/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/bbfem FILES_MATCHING PATTERN "*.hpp")
install(EXPORT bbfemTargets NAMESPACE bbfem:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bbfem)
configure_package_config_file(cmake/bbfemConfig.cmake.in
  ${PROJECT_BINARY_DIR}/bbfemConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bbfem)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/bbfemConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/bbfemConfig.cmake ${PROJECT_BINARY_DIR}/bbfemConfigVersion.cmake
  cmake/FindKLU.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bbfem)
