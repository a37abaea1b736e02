target_sources(bbfem PRIVATE boundary.cpp dof_map.cpp element.cpp matrix_properties.cpp mechanical_system.cpp model.cpp parallel_assembly.cpp probe.cpp static_solver.cpp material_regions.cpp)
