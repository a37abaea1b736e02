# The bbfem command-line program and the teaching examples.
add_executable(bbfem_cli
  bbfem/main.cpp
  bbfem/scene_setup.cpp
  bbfem/run_static.cpp
  bbfem/run_dynamic.cpp
  bbfem/run_control.cpp
  bbfem/integrator_setup.cpp
  bbfem/divergence_check.cpp
  bbfem/load_work.cpp
  bbfem/compare.cpp
  bbfem/reference_cache.cpp
  bbfem/svg_plot.cpp
  bbfem/outputs.cpp
  bbfem/mesh_commands.cpp
  bbfem/modes.cpp
  bbfem/stability.cpp)
set_target_properties(bbfem_cli PROPERTIES OUTPUT_NAME bbfem)
target_sources(bbfem_cli PRIVATE bbfem/reaction_output.cpp)
# `bbfem stability` finds the shipped suite here when it is not next to the executable.
target_compile_definitions(bbfem_cli PRIVATE BBFEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bbfem_cli PRIVATE bbfem::integrators bbfem::scene bbfem::meshing nlohmann_json::nlohmann_json)
bbfem_warnings(bbfem_cli)
install(TARGETS bbfem_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Teaching programs: one idea each, each run as a test.
foreach(example squashed_cube twisted_bar cantilever_vibration)
  add_executable(${example} teaching/${example}.cpp)
  target_link_libraries(${example} PRIVATE bbfem::integrators bbfem::scene bbfem::meshing)
  bbfem_warnings(${example})
  if(BBFEM_BUILD_TESTS)
    # Each runs in its own fresh folder, build/examples/test-output/<name>,
    # so that what it writes (twisted_bar_out/ ...) stays out of build/.
    set(out ${CMAKE_CURRENT_BINARY_DIR}/test-output/${example})
    add_test(NAME example_${example}_output_dir
      COMMAND ${CMAKE_COMMAND} -DDIR=${out} -P ${PROJECT_SOURCE_DIR}/cmake/fresh_dir.cmake)
    set_tests_properties(example_${example}_output_dir PROPERTIES FIXTURES_SETUP example_${example}_dir)
    add_test(NAME example_${example} COMMAND ${example} WORKING_DIRECTORY ${out})
    set_tests_properties(example_${example} PROPERTIES FIXTURES_REQUIRED example_${example}_dir)
  endif()
endforeach()

# The corotational against the neo-Hookean material at large strain (README,
# "A hyperelastic reference material: neo-Hookean").
add_executable(hyperelastic_study studies/hyperelastic_study.cpp)
target_link_libraries(hyperelastic_study PRIVATE bbfem::bbfem)
bbfem_warnings(hyperelastic_study)
if(BBFEM_BUILD_TESTS)
  add_test(NAME example_hyperelastic_study_quick COMMAND hyperelastic_study --quick
           --out ${CMAKE_CURRENT_BINARY_DIR}/test-output/hyperelastic_study)
endif()

# The accuracy-per-cost study (README, "Linear against quadratic elements,
# and the two corotational forces"); it shares the SVG plot of `bbfem compare`.
add_executable(element_study studies/element_study.cpp bbfem/svg_plot.cpp)
target_link_libraries(element_study PRIVATE bbfem::integrators bbfem::scene bbfem::meshing)
bbfem_warnings(element_study)
if(BBFEM_BUILD_TESTS)
  # Its reduced set runs as a test (the program's options, files and exit
  # status; tests/test_accuracy_study.cpp asserts the numbers).
  set(out ${CMAKE_CURRENT_BINARY_DIR}/test-output/element_study)
  add_test(NAME example_element_study_quick COMMAND element_study --quick --out ${out})
endif()

# The cantilever's modes against beam theory (README, "Modal analysis
# (`bbfem modes`)"); its --quick set runs as a test.
add_executable(cantilever_modes studies/cantilever_modes.cpp)
target_link_libraries(cantilever_modes PRIVATE bbfem::bbfem)
bbfem_warnings(cantilever_modes)
if(BBFEM_BUILD_TESTS)
  add_test(NAME example_cantilever_modes_quick
    COMMAND cantilever_modes --quick --out ${CMAKE_CURRENT_BINARY_DIR}/test-output/cantilever_modes)
endif()
# Stresses and reactions of a cantilever against beam theory (README,
# "Stresses, strains and reactions"): the figure and the reaction checks.
add_executable(stress_study studies/stress_study.cpp)
target_link_libraries(stress_study PRIVATE bbfem::bbfem)
bbfem_warnings(stress_study)
