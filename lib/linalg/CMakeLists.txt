target_sources(bbfem PRIVATE cholmod_solver.cpp details/checked_solve.cpp klu_solver.cpp newton.cpp solver_choice.cpp sparse_matrix.cpp)
