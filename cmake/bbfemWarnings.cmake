# bbfem_warnings(target...): the warnings every target of this project is
# built with (-Wall -Wextra -Wpedantic with g++ and clang++), in one place
# for the libraries, the program, the examples, the tests and the
# benchmarks. BBFEM_WERROR (off by default; on in the "warnings" preset of
# CMakePresets.json) turns them into errors.
option(BBFEM_WERROR "Treat compiler warnings as errors" OFF)
function(bbfem_warnings)
  foreach(target ${ARGN})
    target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
    if(BBFEM_WERROR)
      target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Werror>)
    endif()
  endforeach()
endfunction()
