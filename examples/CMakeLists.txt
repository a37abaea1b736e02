# The bbfem command-line program and the teaching examples.
add_executable(bbfem_cli
  bbfem/main.cpp
  bbfem/scene_setup.cpp
  bbfem/run_static.cpp
  bbfem/run_dynamic.cpp
  bbfem/integrator_setup.cpp
  bbfem/divergence_check.cpp
  bbfem/compare.cpp
  bbfem/svg_plot.cpp
  bbfem/outputs.cpp
  bbfem/mesh_commands.cpp)
set_target_properties(bbfem_cli PROPERTIES OUTPUT_NAME bbfem)
target_link_libraries(bbfem_cli PRIVATE bbfem::integrators bbfem::scene bbfem::meshing nlohmann_json::nlohmann_json)
target_compile_options(bbfem_cli PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
install(TARGETS bbfem_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Teaching programs: one idea each, each run as a test.
foreach(example squashed_cube twisted_bar cantilever_vibration)
  add_executable(${example} teaching/${example}.cpp)
  target_link_libraries(${example} PRIVATE bbfem::integrators bbfem::scene bbfem::meshing)
  if(BBFEM_BUILD_TESTS)
    add_test(NAME example_${example} COMMAND ${example} WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  endif()
endforeach()
