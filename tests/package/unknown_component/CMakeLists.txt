# Asking for a component bbfem does not have must fail at configure time,
# naming it (the package test expects the failure and its message).
cmake_minimum_required(VERSION 3.25)
project(unknown_component LANGUAGES NONE)
find_package(bbfem REQUIRED COMPONENTS integrators no_such_part)
