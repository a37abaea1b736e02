cmake_minimum_required(VERSION 3.25)
project(bbfem VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BBFEM_WITH_CGAL "Build surface meshing with CGAL Mesh_3 (slow to compile)" ON)
option(BBFEM_WITH_OPENMP "Run the element loops in parallel with OpenMP (OMP_NUM_THREADS threads)" ON)
option(BUILD_SHARED_LIBS "Build shared, versioned libraries (SOVERSION 0) instead of static ones" OFF)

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
include(bbfemSanitize)  # BBFEM_SANITIZE, before any target
include(bbfemWarnings)  # bbfem_warnings(), BBFEM_WERROR
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(KLU REQUIRED)
find_package(CHOLMOD REQUIRED)
# hypre's BoomerAMG for the pcg solver's amg preconditioner: optional (the
# other preconditioners need nothing), on by default where hypre and its MPI
# are found.
find_package(HYPRE QUIET)
option(BBFEM_WITH_HYPRE "Algebraic multigrid (hypre BoomerAMG, with MPI) for the pcg solver" ${HYPRE_FOUND})
if(BBFEM_WITH_HYPRE AND NOT HYPRE_FOUND)
  find_package(HYPRE REQUIRED)
endif()
if(BBFEM_WITH_OPENMP)
  find_package(OpenMP COMPONENTS CXX)
  if(NOT OpenMP_CXX_FOUND)
    message(WARNING "OpenMP not found: the element loops run serially")
  endif()
endif()

# Headers are included as <bbfem/<topic>/x.hpp> in the tree as after install:
# a link farm in the build tree maps bbfem/<topic> onto the source folders.
include(GNUInstallDirs)
set(BBFEM_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${BBFEM_INCLUDE_DIR}/bbfem)
set(BBFEM_LIB_TOPICS bb mesh fem linalg io util scene meshing)
foreach(topic ${BBFEM_LIB_TOPICS})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/lib/${topic} ${BBFEM_INCLUDE_DIR}/bbfem/${topic} SYMBOLIC)
endforeach()
foreach(module materials integrators)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${module} ${BBFEM_INCLUDE_DIR}/bbfem/${module} SYMBOLIC)
endforeach()
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/lib/bbfem.hpp ${BBFEM_INCLUDE_DIR}/bbfem/bbfem.hpp SYMBOLIC)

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

if(BBFEM_SANITIZE)
  # A sanitized library needs the sanitizer runtime wherever it is linked,
  # also in a project that uses the installed package. It also needs the
  # consumer compiled with the same sanitizers: Eigen takes its heap
  # allocator from __SANITIZE_ADDRESS__ (Memory.h: glibc's malloc is not
  # relied on for alignment under AddressSanitizer), so an Eigen vector
  # allocated by the sanitized library and freed by an unsanitized caller
  # is a bad free. Inside this build every target has the flags already.
  string(REPLACE "," "$<COMMA>" sanitize_list "${BBFEM_SANITIZE}")
  target_compile_options(bbfem_materials INTERFACE
    "$<INSTALL_INTERFACE:-fsanitize=${sanitize_list}>")
  target_link_options(bbfem_materials INTERFACE -fsanitize=${BBFEM_SANITIZE})
endif()

# Install and export per component (core, integrators, meshing, scene):
# see cmake/bbfemPackage.cmake.
include(bbfemPackage)
