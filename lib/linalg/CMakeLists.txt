target_sources(bbfem PRIVATE klu_solver.cpp newton.cpp sparse_matrix.cpp)
