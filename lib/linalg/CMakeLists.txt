target_sources(bbfem PRIVATE cholmod_solver.cpp details/checked_solve.cpp klu_solver.cpp newton.cpp pcg_solver.cpp
  generalized_eigen.cpp solver_choice.cpp sparse_matrix.cpp)
if(BBFEM_WITH_HYPRE)
  target_sources(bbfem PRIVATE details/hypre_amg.cpp)
endif()
