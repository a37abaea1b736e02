#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (AddressSanitizer and
# UndefinedBehaviorSanitizer) and runs every input of fuzz/corpus/<reader>/
# once through its target: a crash or sanitizer report fails. Run by ctest
# (test fuzz_corpus_replay) and by hand:
#
#   fuzz/replay_corpus.sh [BUILD_DIR] [--run-only]   # default build/fuzz-replay
#
# --run-only: the targets are already built in BUILD_DIR (ctest's case: the
# main build builds them as the nested project bbfem_fuzz_targets).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build/fuzz-replay}"
if [[ "${2:-}" != --run-only ]]; then
  CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DBBFEM_BUILD_FUZZERS=ON -DBBFEM_WITH_CGAL=OFF -DBBFEM_BUILD_TESTS=OFF \
    -DBBFEM_BUILD_EXAMPLES=OFF -DBBFEM_BUILD_BENCHMARKS=OFF >/dev/null
  cmake --build "$build" --target fuzz_medit fuzz_gmsh fuzz_tetgen fuzz_vtu fuzz_veg
fi
for reader in medit gmsh tetgen vtu veg; do
  count=$(find "$root/fuzz/corpus/$reader" -type f | wc -l)
  # -runs=0: execute the corpus once, no fuzzing.
  "$build/bin/fuzz_$reader" -runs=0 "$root/fuzz/corpus/$reader" 2>"$build/replay_$reader.log" || {
    cat "$build/replay_$reader.log" >&2
    echo "fuzz_$reader failed on its corpus" >&2
    exit 1
  }
  echo "fuzz_$reader: $count corpus inputs replayed cleanly"
done
