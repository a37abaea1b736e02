# Google Benchmark programs. bench_assembly: element matrices, global
# assembly and the pattern build on a ~50k-tet P2 box, and KLU
# analyse / factor / refactor / solve on ~1k- and ~4k-tet P2 boxes.
# Select with --benchmark_filter (e.g. 'Element|Assemble|Pattern' or 'Klu').
add_executable(bench_assembly bench_assembly.cpp)
target_link_libraries(bench_assembly PRIVATE bbfem::bbfem benchmark::benchmark)
target_compile_options(bench_assembly PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)

# bench_corotation: one corotational element evaluation (force; force and
# tangent) for the consistent and the paper force and each tangent.
add_executable(bench_corotation bench_corotation.cpp)
target_link_libraries(bench_corotation PRIVATE bbfem::bbfem benchmark::benchmark)
target_compile_options(bench_corotation PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)

# bench_newton: cost per Newton iteration of IDA and ARKODE with the
# condensed n x n linear solver against full2n (SUNLinSol_KLU on the 2n x 2n
# Newton matrix) on a 1,080-tet corotational P2 box, and the condensed path
# with the CHOLMOD solver (make_cholmod_solver).
add_executable(bench_newton bench_newton.cpp)
target_link_libraries(bench_newton PRIVATE bbfem::integrators benchmark::benchmark)
target_compile_options(bench_newton PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)

# bench_solver_choice: KLU against CHOLMOD, factor (or refactor) plus one
# solve of M + h^2 K on P2 boxes of 24-2,016 tets: the crossover behind
# linear_solver "auto" (lib/linalg/solver_choice.hpp).
add_executable(bench_solver_choice bench_solver_choice.cpp)
target_link_libraries(bench_solver_choice PRIVATE bbfem::bbfem benchmark::benchmark)
target_compile_options(bench_solver_choice PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
