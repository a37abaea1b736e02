# A consumer of the core component alone: find_package(bbfem) without
# components must need Eigen and KLU only (the package test configures this
# with CGAL, SUNDIALS and nlohmann_json hidden).
cmake_minimum_required(VERSION 3.25)
project(core_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(bbfem REQUIRED)
foreach(target bbfem::integrators bbfem::meshing bbfem::scene)
  if(TARGET ${target})
    message(FATAL_ERROR "find_package(bbfem) without components defined ${target}")
  endif()
endforeach()

add_executable(core_consumer main.cpp)
target_link_libraries(core_consumer PRIVATE bbfem::bbfem)
