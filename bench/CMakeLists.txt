# Google Benchmark programs. bench_assembly: element matrices, global
# assembly and the pattern build on a ~50k-tet P2 box, and KLU
# analyse / factor / refactor / solve on ~1k- and ~4k-tet P2 boxes.
# Select with --benchmark_filter (e.g. 'Element|Assemble|Pattern' or 'Klu').
add_executable(bench_assembly bench_assembly.cpp)
target_link_libraries(bench_assembly PRIVATE bbfem::bbfem benchmark::benchmark)
bbfem_warnings(bench_assembly)

# bench_corotation: one corotational element evaluation (force; force and
# tangent) for the consistent and the paper force and each tangent.
add_executable(bench_corotation bench_corotation.cpp)
target_link_libraries(bench_corotation PRIVATE bbfem::bbfem benchmark::benchmark)
bbfem_warnings(bench_corotation)

# bench_newton: cost per Newton iteration of IDA and ARKODE, and where it
# goes (setup, solve, element loops, the rest), with full2n (SUNLinSol_KLU
# on the 2n x 2n Newton matrix) and the condensed n x n path with each
# solver of its table, on a 1,080-tet corotational P2 box.
add_executable(bench_newton bench_newton.cpp)
target_link_libraries(bench_newton PRIVATE bbfem::integrators benchmark::benchmark)
bbfem_warnings(bench_newton)

# bench_iterative: the pcg solver's preconditioner setups (AMG, incomplete
# Cholesky, Jacobi) and solves on ~4k- and ~30k-tet P2 boxes, for the
# effective matrices of ARKODE steps and the stiffness alone.
add_executable(bench_iterative bench_iterative.cpp)
target_link_libraries(bench_iterative PRIVATE bbfem::bbfem benchmark::benchmark)
bbfem_warnings(bench_iterative)

# bench_solvers: the phases of one Newton iteration (rotations and forces,
# tangent and refill, factorization, solve, the rest) per linear solver on
# corotational P2 boxes of 1k, 4k, 12k and 30k tets; scripts/bench_table.py
# turns its JSON output into the README's table.
add_executable(bench_solvers bench_solvers.cpp)
target_link_libraries(bench_solvers PRIVATE bbfem::bbfem benchmark::benchmark)
bbfem_warnings(bench_solvers)

# bench_elements: the element loops alone (internal_force,
# internal_force_and_tangent) on corotational P2 boxes of ~4k and ~30k tets
# with 1 and 2 threads, element evaluations per second and the speed-up.
add_executable(bench_elements bench_elements.cpp)
target_link_libraries(bench_elements PRIVATE bbfem::bbfem benchmark::benchmark)
bbfem_warnings(bench_elements)

# bench_solver_choice: KLU against CHOLMOD, factor (or refactor) plus one
# solve of M + h^2 K on P2 boxes of 24-2,016 tets: the crossover behind
# linear_solver "auto" (lib/linalg/solver_choice.hpp).
add_executable(bench_solver_choice bench_solver_choice.cpp)
target_link_libraries(bench_solver_choice PRIVATE bbfem::bbfem benchmark::benchmark)
bbfem_warnings(bench_solver_choice)
