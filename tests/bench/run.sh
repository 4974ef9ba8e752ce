#!/bin/bash
# tests/bench/run.sh - runs the benchmark programs that `make bench` built,
# collects their CSV in BUILD/bench/, and writes BENCHMARKS.md and
# tests/bench/charts/*.svg (tests/bench/report.py). Builds nothing itself.
#
# Usage: tests/bench/run.sh BUILD QUICK     (QUICK = 0 or 1)
set -o pipefail
BUILD=${1:-build}
QUICK=${2:-0}
OUT="$BUILD/bench"
mkdir -p "$OUT"
Q=
[ "$QUICK" = 1 ] && Q=--quick
SPOT=textures/spot
START=$(date +%s)

step() { printf '\n== [%s/%s] %s (%ss elapsed)\n' "$1" "$2" "$3" "$(( $(date +%s) - START ))"; }

# The machine, the compiler and the flags, for the report.
{
  echo "date=$(date -u '+%Y-%m-%d %H:%M UTC')"
  echo "cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1)"
  echo "cores=$(getconf _NPROCESSORS_ONLN)"
  echo "flags_cpu=$(grep -m1 '^flags' /proc/cpuinfo | grep -o -w -E 'avx2|fma|avx512f|sse4_2' | sort -u | tr '\n' ' ')"
  echo "kernel=$(uname -sr)"
  echo "cc=$(${CC:-cc} --version | head -1)"
  echo "cxx=$(${CXX:-c++} --version | head -1)"
  echo "cflags=${BENCH_FLAGS:-see Makefile}"
  echo "load=$(cut -d' ' -f1-3 /proc/loadavg)"
  echo "quick=$QUICK"
  echo "users=$(who 2>/dev/null | wc -l)"
} > "$OUT/machine.txt"

N=7
[ "$QUICK" = 1 ] && N=6
rc=0
step 1 $N "machine peak"
"$OUT/double/peak" $Q --csv "$OUT/peak.csv" || rc=1
step 2 $N "primitives, double"
"$OUT/double/bench_prim" $Q --csv "$OUT/prim_double.csv" || rc=1
step 3 $N "primitives, float"
"$OUT/float/bench_prim" $Q --csv "$OUT/prim_float.csv" || rc=1
step 4 $N "whole renders and image error, double"
"$OUT/double/bench_render" $Q --dir "$OUT" --spot "$SPOT" --textures textures/ppm || rc=1
if [ "$QUICK" != 1 ]; then
  step 5 $N "whole renders, float"
  "$OUT/float/bench_render" $Q --dir "$OUT" --spot "$SPOT" --textures textures/ppm || rc=1
else
  rm -f "$OUT/render_float.csv"
fi
echo "== texture filters: image error against time (tests/bench/bench_filter.c)"
"$OUT/double/bench_filter" $Q --dir "$OUT" --spot "$SPOT" --textures textures/ppm || rc=1
step $((N - 1)) $N "peers (Embree, OpenImageIO), double"
"$OUT/double/bench_peers" $Q --dir "$OUT" --spot "$SPOT" || rc=1
if [ "$QUICK" != 1 ]; then
  "$OUT/float/bench_peers" $Q --dir "$OUT" --spot "$SPOT" || rc=1
else
  rm -f "$OUT/peers_float.csv"
fi
# Filtered lookups against OpenImageIO (issue 9): double only, part of the peers step.
"$OUT/double/bench_mip" $Q --dir "$OUT" || rc=1
# BVH build beside Embree's, and the renderer on 1 and 2 threads (issue 15):
# both print Markdown tables, which the report quotes.
echo "== BVH build and thread scaling (tests/bench/bench_build.cpp, bench_threads.c)"
REPS=5
[ "$QUICK" = 1 ] && REPS=1
for real in double float; do
  "$OUT/$real/bench_build" --spot "$SPOT" --reps $REPS > "$OUT/build_$real.md" || rc=1
  "$OUT/$real/bench_threads" --reps $((REPS > 3 ? 3 : REPS)) examples/scenes/demo.scene tests/bench/spot.scene \
      > "$OUT/threads_$real.md" || rc=1
done
echo "seconds=$(( $(date +%s) - START ))" >> "$OUT/machine.txt"
echo "load_end=$(cut -d' ' -f1-3 /proc/loadavg)" >> "$OUT/machine.txt"
step $N $N "report"
# A quick run (CI) writes its report next to its CSV, so it never replaces
# the committed BENCHMARKS.md of a full run.
MD=BENCHMARKS.md CHARTS=tests/bench/charts
[ "$QUICK" = 1 ] && MD="$OUT/BENCHMARKS.md" CHARTS="$OUT/charts"
if command -v python3 >/dev/null 2>&1; then
  python3 tests/bench/report.py "$OUT" "$MD" "$CHARTS" || rc=1
else
  echo "bench: python3 not found: the CSV is in $OUT, but no $MD or charts were written"
fi
echo "bench: $(( $(date +%s) - START )) s; wrote $MD, $CHARTS/*.svg, $OUT/*.csv"
exit $rc
