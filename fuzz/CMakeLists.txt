# libFuzzer targets, one per mesh reader: fuzz_medit, fuzz_gmsh, fuzz_tetgen,
# fuzz_vtu, fuzz_veg. Configure with clang and -DBBFEM_BUILD_FUZZERS=ON (see
# run_fuzzers.sh). The readers are compiled here a second time, with
# coverage instrumentation and the sanitizers, into a library of their own:
# the rest of bbfem needs neither and is built as usual.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "BBFEM_BUILD_FUZZERS needs clang (libFuzzer): configure with CXX=clang++ "
                      "(found ${CMAKE_CXX_COMPILER_ID})")
endif()

set(BBFEM_FUZZ_SANITIZERS address,undefined)
# Assertions on (Eigen's and libstdc++'s bounds checks) whatever the build type.
set(BBFEM_FUZZ_COMPILE_OPTIONS -g -O1 -fno-omit-frame-pointer -fno-sanitize-recover=all
  -UNDEBUG -D_GLIBCXX_ASSERTIONS)

file(GLOB BBFEM_FUZZ_READER_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lib/mesh/mesh_io*.cpp)
add_library(bbfem_mesh_io_fuzz STATIC ${BBFEM_FUZZ_READER_SOURCES}
  ${PROJECT_SOURCE_DIR}/lib/mesh/veg_file.cpp ${PROJECT_SOURCE_DIR}/lib/mesh/tet_mesh.cpp
  ${PROJECT_SOURCE_DIR}/lib/io/atomic_file.cpp)
target_include_directories(bbfem_mesh_io_fuzz PUBLIC ${BBFEM_INCLUDE_DIR})
target_link_libraries(bbfem_mesh_io_fuzz PUBLIC Eigen3::Eigen)
target_compile_options(bbfem_mesh_io_fuzz PRIVATE ${BBFEM_FUZZ_COMPILE_OPTIONS}
  -fsanitize=fuzzer-no-link,${BBFEM_FUZZ_SANITIZERS})

foreach(reader medit gmsh tetgen vtu veg)
  add_executable(fuzz_${reader} fuzz_${reader}.cpp)
  target_link_libraries(fuzz_${reader} PRIVATE bbfem_mesh_io_fuzz)
  target_compile_options(fuzz_${reader} PRIVATE ${BBFEM_FUZZ_COMPILE_OPTIONS}
    -fsanitize=fuzzer,${BBFEM_FUZZ_SANITIZERS})
  target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer,${BBFEM_FUZZ_SANITIZERS})
endforeach()
