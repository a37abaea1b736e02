target_sources(bbfem PRIVATE boundary.cpp dof_map.cpp element.cpp matrix_properties.cpp mechanical_system.cpp model.cpp probe.cpp static_solver.cpp)
