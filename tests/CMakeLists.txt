# One GoogleTest program per module: tests/test_<module>.cpp.
include(GoogleTest)
file(GLOB BBFEM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${BBFEM_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE bbfem::integrators bbfem::scene bbfem::meshing GTest::gtest_main)
  if(name STREQUAL "test_cli")
    target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json)  # reads stats.json
  endif()
  target_compile_definitions(${name} PRIVATE
    BBFEM_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    BBFEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BBFEM_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endforeach()

# Scene-level tests run the bbfem program itself.
if(TARGET bbfem_cli AND TARGET test_cli)
  add_dependencies(test_cli bbfem_cli)
endif()

# The fuzz targets, built with clang and the sanitizers, replay their corpora.
find_program(BBFEM_CLANGXX clang++)
if(BBFEM_CLANGXX)
  add_test(NAME fuzz_corpus_replay
    COMMAND bash ${PROJECT_SOURCE_DIR}/fuzz/replay_corpus.sh ${PROJECT_BINARY_DIR}/fuzz-replay)
else()
  message(WARNING "clang++ not found: the sanitized fuzz-corpus replay test is not registered")
endif()

# The installed package, used from separate projects (tests/package/).
add_subdirectory(package)
