target_sources(bbfem PRIVATE beam_theory.cpp boundary.cpp dof_map.cpp element.cpp material_regions.cpp matrix_properties.cpp mechanical_system.cpp modal_analysis.cpp model.cpp parallel_assembly.cpp prescribed_motion.cpp probe.cpp static_solver.cpp time_function.cpp)
target_sources(bbfem PRIVATE reactions.cpp stress.cpp)
