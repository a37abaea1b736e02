target_sources(bbfem PRIVATE cholmod_solver.cpp details/checked_solve.cpp klu_solver.cpp newton.cpp pcg_solver.cpp
  generalized_eigen.cpp solver_choice.cpp sparse_matrix.cpp)
if(BBFEM_WITH_HYPRE)
  target_sources(bbfem PRIVATE details/hypre_amg.cpp)
endif()
# Spectra (header-only; Debian's libspectra-dev) for the Lanczos method of
# generalized_eigen.cpp: used by that file alone and named by no installed
# header, so a consumer of the installed package does not need it.
# BBFEM_WITH_SPECTRA=OFF builds without it even where it is installed.
find_path(SPECTRA_INCLUDE_DIR Spectra/SymGEigsShiftSolver.h)
option(BBFEM_WITH_SPECTRA "Lanczos eigensolver and `bbfem modes` with Spectra (header-only)" ON)
if(BBFEM_WITH_SPECTRA AND SPECTRA_INCLUDE_DIR)
  # A property of that one source (of the target made in the parent folder).
  set(source ${CMAKE_CURRENT_SOURCE_DIR}/generalized_eigen.cpp)
  set_property(SOURCE ${source} TARGET_DIRECTORY bbfem APPEND PROPERTY COMPILE_DEFINITIONS BBFEM_HAVE_SPECTRA=1)
  if(NOT SPECTRA_INCLUDE_DIR IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES)
    set_property(SOURCE ${source} TARGET_DIRECTORY bbfem APPEND PROPERTY INCLUDE_DIRECTORIES ${SPECTRA_INCLUDE_DIR})
  endif()
  message(STATUS "Spectra: ${SPECTRA_INCLUDE_DIR} (bbfem modes, Lanczos eigensolver)")
else()
  message(WARNING "Spectra (libspectra-dev) not found or BBFEM_WITH_SPECTRA=OFF: `bbfem modes` and the Lanczos "
    "eigensolver are disabled")
endif()
