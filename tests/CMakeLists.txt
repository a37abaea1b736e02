# One GoogleTest program per module: tests/test_<module>.cpp.
include(GoogleTest)
file(GLOB BBFEM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${BBFEM_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE bbfem::integrators bbfem::scene bbfem::meshing GTest::gtest_main)
  bbfem_warnings(${name})
  if(name MATCHES "^test_cli")
    target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json)  # reads stats.json
    if(TARGET bbfem_cli)
      add_dependencies(${name} bbfem_cli)  # scene-level tests run the bbfem program itself
    endif()
  endif()
  target_compile_definitions(${name} PRIVATE
    BBFEM_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    BBFEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BBFEM_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endforeach()

# The fuzz targets, built with clang and the sanitizers, replay their
# corpora. They are a nested clang project (libFuzzer needs clang, the rest of
# the build may use g++), configured and built as a step of the build, so the
# test only runs them.
find_program(BBFEM_CLANGXX clang++)
find_program(BBFEM_CLANG clang)
if(BBFEM_CLANGXX AND BBFEM_CLANG)
  include(ExternalProject)
  set(BBFEM_FUZZ_TARGETS fuzz_medit fuzz_gmsh fuzz_tetgen fuzz_vtu fuzz_veg)
  set(BBFEM_FUZZ_BUILD_COMMAND ${CMAKE_COMMAND} --build <BINARY_DIR>)
  foreach(target ${BBFEM_FUZZ_TARGETS})
    list(APPEND BBFEM_FUZZ_BUILD_COMMAND --target ${target})
  endforeach()
  ExternalProject_Add(bbfem_fuzz_targets
    SOURCE_DIR ${PROJECT_SOURCE_DIR}
    BINARY_DIR ${PROJECT_BINARY_DIR}/fuzz-replay
    CMAKE_ARGS -DCMAKE_C_COMPILER=${BBFEM_CLANG} -DCMAKE_CXX_COMPILER=${BBFEM_CLANGXX}
      -DCMAKE_BUILD_TYPE=Release -DBBFEM_BUILD_FUZZERS=ON -DBBFEM_WITH_CGAL=OFF -DBBFEM_BUILD_TESTS=OFF
      -DBBFEM_BUILD_EXAMPLES=OFF -DBBFEM_BUILD_BENCHMARKS=OFF
    BUILD_COMMAND ${BBFEM_FUZZ_BUILD_COMMAND}
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON)  # the nested build tracks the sources itself
  add_test(NAME fuzz_corpus_replay
    COMMAND bash ${PROJECT_SOURCE_DIR}/fuzz/replay_corpus.sh ${PROJECT_BINARY_DIR}/fuzz-replay --run-only)
else()
  message(WARNING "clang/clang++ not found: the sanitized fuzz-corpus replay test is not registered")
endif()

# The installed package, used from separate projects (tests/package/).
add_subdirectory(package)
