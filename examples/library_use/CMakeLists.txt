# bbfem as a user links it: a separate project against the installed
# package. See main.cpp for the command lines.
cmake_minimum_required(VERSION 3.25)
project(library_use LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The core (bbfem::bbfem) comes with every component; integrators adds
# bbfem::integrators and finds SUNDIALS. Neither CGAL nor the scene's JSON
# library is needed.
find_package(bbfem 0.1 REQUIRED COMPONENTS integrators)

add_executable(library_use main.cpp)
target_link_libraries(library_use PRIVATE bbfem::integrators)
