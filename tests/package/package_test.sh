#!/usr/bin/env bash
# The installed package as a user meets it: install the build into a
# prefix, then configure, build and run a separate consumer project against
# that prefix and check what it prints.
#
#   package_test.sh install BUILD PREFIX [COMPONENT]   # all, or one install component
#   package_test.sh umbrella SOURCE        # lib/bbfem.hpp includes every public core header
#   package_test.sh core SOURCE BUILD PREFIX [cmake args]         # prints num_free 216
#   package_test.sh library_use SOURCE BUILD PREFIX [cmake args]  # 3 integrators agree to 1 %
#   package_test.sh unknown SOURCE BUILD PREFIX [cmake args]      # configure fails, naming the component
#   package_test.sh doxygen SOURCE OUT     # `doxygen Doxyfile` into OUT, fails on any warning
set -euo pipefail
cmake=${CMAKE:-cmake}  # the cmake that configured the build, from ctest

mode=$1
shift

if [[ $mode == install ]]; then
  build=$1 prefix=$2 component=${3:-}
  rm -rf "$prefix"
  "$cmake" --install "$build" --prefix "$prefix" ${component:+--component "$component"} >/dev/null
  test -f "$prefix/include/bbfem/bbfem.hpp"
  if find "$prefix/include" -name details | grep -q .; then
    echo "FAIL: details/ folders were installed:" && find "$prefix/include" -name details
    exit 1
  fi
  echo "installed ${component:-everything} into $prefix"
  exit 0
fi

if [[ $mode == umbrella ]]; then
  cd "$1"
  missing=0
  for header in lib/{bb,mesh,fem,linalg,io,util}/*.hpp materials/*.hpp; do
    include=bbfem/${header#lib/}
    if ! grep -qx "#include <$include>" lib/bbfem.hpp; then
      echo "FAIL: lib/bbfem.hpp does not include <$include>"
      missing=1
    fi
  done
  [[ $missing == 0 ]] && echo "lib/bbfem.hpp includes every public core header"
  exit $missing
fi

if [[ $mode == doxygen ]]; then
  source=$1 out=$2
  rm -rf "$out" && mkdir -p "$out"
  cd "$source"
  { cat Doxyfile; echo "OUTPUT_DIRECTORY = $out"; echo "WARN_LOGFILE = $out/warnings.log"; } | doxygen - >/dev/null
  if [[ -s $out/warnings.log ]]; then
    echo "FAIL: doxygen warned:" && cat "$out/warnings.log"
    exit 1
  fi
  echo "doxygen: no warnings, $out/html/index.html"
  exit 0
fi

source=$1 build=$2 prefix=$3
shift 3
rm -rf "$build"

if [[ $mode == unknown ]]; then
  if "$cmake" -S "$source" -B "$build" -DCMAKE_PREFIX_PATH="$prefix" "$@" >"$build.log" 2>&1; then
    echo "FAIL: configuring with an unknown component succeeded"
    exit 1
  fi
  if ! grep -q 'unknown component "no_such_part"' "$build.log"; then
    echo "FAIL: the error does not name the unknown component:" && cat "$build.log"
    exit 1
  fi
  grep -A3 'unknown component' "$build.log"
  exit 0
fi

"$cmake" -S "$source" -B "$build" -DCMAKE_PREFIX_PATH="$prefix" "$@" >"$build.log" 2>&1 \
  || { cat "$build.log"; exit 1; }
grep -qx "bbfem_DIR:PATH=$prefix/.*" "$build/CMakeCache.txt" \
  || { echo "FAIL: bbfem was not found in $prefix:"; grep bbfem_DIR "$build/CMakeCache.txt"; exit 1; }
"$cmake" --build "$build" >>"$build.log" 2>&1 || { cat "$build.log"; exit 1; }
name=$(basename "$source")
output=$("$build/$name")
echo "$output"

case $mode in
  core)
    [[ $output == "num_free 216" ]] || { echo "FAIL: expected 'num_free 216'"; exit 1; }
    ;;
  library_use)
    # Three lines, `<method> <tip uz>` in this order, finite and nonzero,
    # whose largest and smallest differ by at most 1 % of their mean.
    awk '
      { method[NR] = $1; value[NR] = $2 }
      END {
        expected[1] = "implicit-euler"; expected[2] = "ida"; expected[3] = "arkode"
        if (NR != 3) { print "FAIL: expected 3 lines, got " NR; exit 1 }
        mean = 0
        for (i = 1; i <= 3; ++i) {
          if (method[i] != expected[i]) { print "FAIL: line " i " is " method[i] ", expected " expected[i]; exit 1 }
          if (value[i] !~ /^[-+]?[0-9]+(\.[0-9]*)?([eE][-+]?[0-9]+)?$/ || value[i] + 0 == 0) {
            print "FAIL: " method[i] " printed " value[i] ", not a finite nonzero number"; exit 1
          }
          mean += value[i] / 3
        }
        lo = value[1]; hi = value[1]
        for (i = 2; i <= 3; ++i) { if (value[i] < lo) lo = value[i]; if (value[i] > hi) hi = value[i] }
        spread = (hi - lo) / (mean < 0 ? -mean : mean)
        if (spread > 0.01) { printf "FAIL: the values spread by %.2f %% of their mean\n", 100 * spread; exit 1 }
        printf "the three integrators agree to %.3f %%\n", 100 * spread
      }' <<<"$output"
    ;;
  *)
    echo "unknown mode $mode" && exit 2
    ;;
esac
