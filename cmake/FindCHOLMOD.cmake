# Finds SuiteSparse's CHOLMOD (with AMD, CAMD, COLAMD, CCOLAMD) as installed
# by Debian's libsuitesparse-dev, which ships no CMake package of its own.
# Its BLAS and LAPACK (and METIS) come with libcholmod.so's own dependencies.
# Defines the imported target CHOLMOD::CHOLMOD.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
foreach(lib cholmod amd camd colamd ccolamd suitesparseconfig)
  find_library(CHOLMOD_${lib}_LIBRARY ${lib})
  list(APPEND CHOLMOD_LIBRARIES ${CHOLMOD_${lib}_LIBRARY})
endforeach()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(CHOLMOD REQUIRED_VARS CHOLMOD_INCLUDE_DIR
  CHOLMOD_cholmod_LIBRARY CHOLMOD_amd_LIBRARY CHOLMOD_camd_LIBRARY CHOLMOD_colamd_LIBRARY
  CHOLMOD_ccolamd_LIBRARY CHOLMOD_suitesparseconfig_LIBRARY)
if(CHOLMOD_FOUND AND NOT TARGET CHOLMOD::CHOLMOD)
  add_library(CHOLMOD::CHOLMOD INTERFACE IMPORTED)
  set_target_properties(CHOLMOD::CHOLMOD PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${CHOLMOD_LIBRARIES}")
endif()
mark_as_advanced(CHOLMOD_INCLUDE_DIR)
