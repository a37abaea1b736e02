# The installed package as a user meets it. package_install installs this
# build into a prefix under the build tree (ctest runs after the build, so
# the install tree is complete), package_install_core only the core install
# component into another; the others configure, build and run separate
# projects against a prefix with the same compiler and generator:
#   package_library_use        examples/library_use, find_package(bbfem
#                              COMPONENTS integrators): three integrators
#                              agree on the tip displacement
#   package_core_consumer      core_consumer/, find_package(bbfem) against
#                              the core alone, with CGAL, SUNDIALS and
#                              nlohmann_json hidden
#   package_unknown_component  unknown_component/: find_package fails and
#                              names the component
# package_umbrella_complete checks that <bbfem/bbfem.hpp> includes every
# public core header, and doxygen_warnings_free runs `doxygen Doxyfile`
# (when doxygen is installed), failing on any warning.
set(prefix ${CMAKE_CURRENT_BINARY_DIR}/prefix)
set(prefix_core ${CMAKE_CURRENT_BINARY_DIR}/prefix-core)
set(script ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh)
set(consumer_args -G ${CMAKE_GENERATOR} -DCMAKE_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
  -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER} -DCMAKE_BUILD_TYPE=Release)

add_test(NAME package_install COMMAND bash ${script} install ${PROJECT_BINARY_DIR} ${prefix})
set_tests_properties(package_install PROPERTIES FIXTURES_SETUP bbfem_package)
add_test(NAME package_install_core COMMAND bash ${script} install ${PROJECT_BINARY_DIR} ${prefix_core} core)
set_tests_properties(package_install_core PROPERTIES FIXTURES_SETUP bbfem_package_core)

add_test(NAME package_library_use COMMAND bash ${script} library_use
  ${PROJECT_SOURCE_DIR}/examples/library_use ${CMAKE_CURRENT_BINARY_DIR}/library_use ${prefix}
  ${consumer_args})
add_test(NAME package_core_consumer COMMAND bash ${script} core
  ${CMAKE_CURRENT_SOURCE_DIR}/core_consumer ${CMAKE_CURRENT_BINARY_DIR}/core_consumer ${prefix_core}
  ${consumer_args} -DCMAKE_DISABLE_FIND_PACKAGE_CGAL=ON -DCMAKE_DISABLE_FIND_PACKAGE_SUNDIALS=ON
  -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON)
add_test(NAME package_unknown_component COMMAND bash ${script} unknown
  ${CMAKE_CURRENT_SOURCE_DIR}/unknown_component ${CMAKE_CURRENT_BINARY_DIR}/unknown_component ${prefix}
  -G ${CMAKE_GENERATOR} -DCMAKE_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM})
set_tests_properties(package_library_use package_unknown_component PROPERTIES
  FIXTURES_REQUIRED bbfem_package)
set_tests_properties(package_core_consumer PROPERTIES FIXTURES_REQUIRED bbfem_package_core)
set(package_timeout 120)
if(BBFEM_SANITIZE)
  set(package_timeout 1800)  # sanitized programs run 10-100 times slower
endif()
set_tests_properties(package_install package_install_core package_library_use package_core_consumer
  package_unknown_component PROPERTIES ENVIRONMENT CMAKE=${CMAKE_COMMAND} TIMEOUT ${package_timeout})
add_test(NAME package_umbrella_complete COMMAND bash ${script} umbrella ${PROJECT_SOURCE_DIR})

find_program(BBFEM_DOXYGEN doxygen)
if(BBFEM_DOXYGEN)
  add_test(NAME doxygen_warnings_free COMMAND bash ${script} doxygen ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/doc)
else()
  message(STATUS "doxygen not found: the doxygen_warnings_free test is not registered")
endif()
