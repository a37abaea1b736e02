target_sources(bbfem PRIVATE klu_solver.cpp sparse_matrix.cpp)
