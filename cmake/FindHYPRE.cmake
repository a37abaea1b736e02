# Finds hypre (LLNL's scalable linear solvers) as installed by Debian's
# libhypre-dev, which ships no CMake package of its own, with the MPI it was
# built with (OpenMPI on Debian: libopenmpi-dev). Defines the imported
# target HYPRE::HYPRE (hypre + MPI's C library).
find_path(HYPRE_INCLUDE_DIR HYPRE.h PATH_SUFFIXES hypre)
find_library(HYPRE_LIBRARY NAMES HYPRE)
# MPI's C interface through the CXX component (bbfem enables only C++),
# without the deprecated C++ bindings.
set(MPI_CXX_SKIP_MPICXX TRUE)
find_package(MPI QUIET COMPONENTS CXX)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(HYPRE REQUIRED_VARS HYPRE_INCLUDE_DIR HYPRE_LIBRARY MPI_CXX_FOUND)
if(HYPRE_FOUND AND NOT TARGET HYPRE::HYPRE)
  add_library(HYPRE::HYPRE INTERFACE IMPORTED)
  set_target_properties(HYPRE::HYPRE PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${HYPRE_INCLUDE_DIR};${MPI_CXX_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES "${HYPRE_LIBRARY};${MPI_CXX_LIBRARIES}")
endif()
mark_as_advanced(HYPRE_INCLUDE_DIR HYPRE_LIBRARY)
