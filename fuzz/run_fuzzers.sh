#!/usr/bin/env bash
# Builds the libFuzzer targets with clang in build-fuzz/ and runs each for a
# bounded time on its seed corpus (fuzz/corpus/<reader>/) and dictionary
# (fuzz/dict/<reader>.dict), writing new inputs to a scratch corpus outside
# the repository.
#
#   fuzz/run_fuzzers.sh [seconds per target, default 60] [reader...]
#
# Readers: medit gmsh tetgen vtu veg (default: all). Environment:
#   FUZZ_PARALLEL   targets run at the same time (default 1; the build is
#                   done once, before any of them starts)
#   FUZZ_SCRATCH    scratch folder (default: a new one under ${TMPDIR:-/tmp})
#   FUZZ_JOBS       parallel build jobs (default 2)
#   FUZZ_BUILD_DIR  build folder (default: build-fuzz at the top of the repo)
# A crash, leak, timeout or sanitizer report stops that target and leaves
# <reader>-crash-*/-leak-*/-timeout-* in the scratch folder, and the script
# then exits non-zero. Needs clang with the libFuzzer runtime (Debian:
# clang-14 and libclang-rt-14-dev).
set -euo pipefail

seconds="${1:-60}"
shift || true
readers=("$@")
[ ${#readers[@]} -eq 0 ] && readers=(medit gmsh tetgen vtu veg)
case "$seconds" in '' | *[!0-9]*) echo "usage: $0 [seconds] [reader...]" >&2; exit 2 ;; esac
for reader in "${readers[@]}"; do
  case "$reader" in medit | gmsh | tetgen | vtu | veg) ;; *) echo "unknown reader '$reader'" >&2; exit 2 ;; esac
done
parallel="${FUZZ_PARALLEL:-1}"

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FUZZ_BUILD_DIR:-$root/build-fuzz}"
scratch="${FUZZ_SCRATCH:-$(mktemp -d "${TMPDIR:-/tmp}/bbfem-fuzz.XXXXXX")}"
mkdir -p "$scratch" "$build"

cd "$root"
targets=()
for reader in "${readers[@]}"; do targets+=("fuzz_$reader"); done
# One build at a time, should two runs of this script overlap.
(
  flock 9
  CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja \
    -DBBFEM_BUILD_FUZZERS=ON -DBBFEM_WITH_CGAL=OFF -DBBFEM_BUILD_TESTS=OFF \
    -DBBFEM_BUILD_EXAMPLES=OFF -DBBFEM_BUILD_BENCHMARKS=OFF >/dev/null
  cmake --build "$build" --target "${targets[@]}" -j "${FUZZ_JOBS:-2}"
) 9>"$build/.run_fuzzers.lock"

# Runs one target; its output goes to $scratch/<reader>.log.
fuzz_one() {
  local reader="$1" seeds="$root/fuzz/corpus/$1" out="$scratch/$1" dict=()
  mkdir -p "$out"
  [ -f "$root/fuzz/dict/$reader.dict" ] && dict=(-dict="$root/fuzz/dict/$reader.dict")
  echo "== fuzz_$reader: ${seconds}s, seeds $seeds, new inputs in $out"
  "$build/bin/fuzz_$reader" "$out" "$seeds" "${dict[@]}" \
    -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
    -print_final_stats=1 -artifact_prefix="$scratch/$reader-" >"$scratch/$reader.log" 2>&1
}

report() {
  local reader="$1" rc="$2"
  grep -E '^#[0-9]+[[:space:]]+(INITED|DONE)|^stat::(number_of_executed_units|peak_rss_mb)|ERROR|SUMMARY|Test unit written' \
    "$scratch/$reader.log" | sed "s/^/[$reader] /" || true
  if [ "$rc" -ne 0 ]; then
    echo "!! fuzz_$reader failed (exit $rc): see $scratch/$reader.log and $scratch/$reader-*" >&2
    return 1
  fi
}

status=0
i=0
while [ $i -lt ${#readers[@]} ]; do
  batch=("${readers[@]:$i:$parallel}")
  pids=()
  for reader in "${batch[@]}"; do
    fuzz_one "$reader" &
    pids+=($!)
  done
  for k in "${!batch[@]}"; do
    rc=0
    wait "${pids[$k]}" || rc=$?
    report "${batch[$k]}" "$rc" || status=1
  done
  i=$((i + parallel))
done
echo "scratch corpus and logs: $scratch"
exit $status
