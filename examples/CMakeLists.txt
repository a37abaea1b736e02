# The bbfem command-line program and the teaching examples.
add_executable(bbfem_cli
  bbfem/main.cpp
  bbfem/scene_setup.cpp
  bbfem/run_static.cpp
  bbfem/run_dynamic.cpp
  bbfem/outputs.cpp)
set_target_properties(bbfem_cli PROPERTIES OUTPUT_NAME bbfem)
target_link_libraries(bbfem_cli PRIVATE bbfem::integrators)
target_compile_options(bbfem_cli PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
install(TARGETS bbfem_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
