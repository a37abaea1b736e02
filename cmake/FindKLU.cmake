# Finds SuiteSparse's KLU (with AMD, COLAMD, BTF) as installed by Debian's
# libsuitesparse-dev, which ships no CMake package of its own.
# Defines the imported target KLU::KLU.
find_path(KLU_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse)
foreach(lib klu amd colamd btf suitesparseconfig)
  find_library(KLU_${lib}_LIBRARY ${lib})
  list(APPEND KLU_LIBRARIES ${KLU_${lib}_LIBRARY})
endforeach()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(KLU REQUIRED_VARS KLU_INCLUDE_DIR
  KLU_klu_LIBRARY KLU_amd_LIBRARY KLU_colamd_LIBRARY KLU_btf_LIBRARY KLU_suitesparseconfig_LIBRARY)
if(KLU_FOUND AND NOT TARGET KLU::KLU)
  add_library(KLU::KLU INTERFACE IMPORTED)
  set_target_properties(KLU::KLU PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${KLU_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${KLU_LIBRARIES}")
endif()
mark_as_advanced(KLU_INCLUDE_DIR)
