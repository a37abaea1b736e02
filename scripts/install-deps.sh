#!/usr/bin/env bash
# Installs the Debian 12 packages bbfem builds and tests with (run as root).
# libcgal-demo only brings the sample surfaces (elephant, bunny, ...) that the
# surface-meshing tests and the elephant example extract at test time; clang
# and libclang-rt-14-dev build the sanitized fuzz targets that replay their
# corpora in the test suite; doxygen builds the API documentation
# (`doxygen Doxyfile`) and its warnings-free test; libopenblas0-pthread
# replaces the reference BLAS that CHOLMOD links (its supernodal
# factorization is several times faster with it). The pthreads build, not
# the OpenMP one: with no OPENBLAS_NUM_THREADS it takes its thread count
# from OMP_NUM_THREADS like bbfem's OpenMP element loops, the two pools
# work in different phases (factorization; element loops), and on this
# shared 2-core machine libopenblas0-openmp's spinning threads made one
# 4,200-tet CHOLMOD factorization 10-15x slower (README, "Parallel element
# loops"). libhypre-dev brings BoomerAMG, the algebraic multigrid
# preconditioner of the pcg solver (optional: CMake's BBFEM_WITH_HYPRE is on
# when it is found), and Debian's hypre is built with OpenMPI, whose headers
# and libraries come with libopenmpi-dev. libspectra-dev (header-only, on
# Eigen) brings the shift-invert Lanczos solver of `bbfem modes`.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends \
  build-essential cmake ninja-build pkg-config \
  libeigen3-dev libsuitesparse-dev libsundials-dev libcgal-dev libgmp-dev libmpfr-dev \
  nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev \
  libcgal-demo clang libclang-rt-14-dev doxygen libopenblas0-pthread \
  libhypre-dev libopenmpi-dev libspectra-dev >/dev/null
echo "bbfem: dependencies installed"
