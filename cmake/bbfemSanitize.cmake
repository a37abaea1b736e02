# BBFEM_SANITIZE: compile and link everything this project builds (library,
# program, examples, tests, benchmarks) with the given sanitizers, e.g.
# -DBBFEM_SANITIZE=address,undefined (the "asan" preset in
# CMakePresets.json). Empty (the default) builds without them.
#
# The flags go onto every target through add_compile_options and
# add_link_options, so this file is included before any target is made.
# Undefined behaviour aborts (-fno-sanitize-recover), so that a test with UB
# fails instead of printing a report and passing; _GLIBCXX_ASSERTIONS adds
# libstdc++'s cheap bounds checks. Third-party libraries (OpenBLAS,
# SUNDIALS, SuiteSparse, hypre, OpenMPI) are not instrumented: their known
# reports are suppressed, narrowly, by cmake/sanitizers/*.supp, which the
# "asan" test preset names in ASAN_OPTIONS / LSAN_OPTIONS / UBSAN_OPTIONS.
set(BBFEM_SANITIZE "" CACHE STRING
  "Sanitizers for every target, e.g. address,undefined (empty: none)")
if(BBFEM_SANITIZE)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "^(GNU|Clang)$")
    message(FATAL_ERROR "BBFEM_SANITIZE=${BBFEM_SANITIZE} needs g++ or clang++ "
      "(found ${CMAKE_CXX_COMPILER_ID})")
  endif()
  set(BBFEM_SANITIZE_FLAGS -fsanitize=${BBFEM_SANITIZE} -fno-omit-frame-pointer)
  if(BBFEM_SANITIZE MATCHES "undefined")
    list(APPEND BBFEM_SANITIZE_FLAGS -fno-sanitize-recover=undefined)
  endif()
  add_compile_options(${BBFEM_SANITIZE_FLAGS} -D_GLIBCXX_ASSERTIONS)
  add_link_options(-fsanitize=${BBFEM_SANITIZE})
  message(STATUS "bbfem: sanitizers ${BBFEM_SANITIZE}")
endif()
