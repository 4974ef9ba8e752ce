#!/bin/sh
# tests/bench/startup.sh UVTRACE [N] - how long the uvtrace command takes to
# start and finish small jobs, and how much memory it peaks at: --version,
# --help, a 64 x 48 render of a scene with one PPM texture to a PPM, and a
# warp of a PPM to a PPM. Prints, per job, the median wall time of N runs
# (default 15) in milliseconds and the largest maximum resident set size
# (GNU time's %M) in MiB, and, with valgrind, the instructions of one run
# (callgrind's Ir: unlike wall time, it does not depend on the machine's
# load; the wall time of render and warp includes the fsync of the output).
# Not a test: it asserts nothing. A PNG row (the first use of OpenImageIO)
# is added when the command can write PNG.
set -u
uvt=${1:?usage: tests/bench/startup.sh UVTRACE [N]}
n=${2:-15}
cd "$(dirname "$0")/../.." || exit 1
root=$(pwd)
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
cat >"$tmp/small.scene" <<EOS
camera eye 0 0 4 look_at 0 0 0 fov 40 size 64 48
light point 3 5 4 color 20 20 20
texture grid "$root/textures/ppm/checker_8x8.ppm"
material m texture grid filter bilinear wrap repeat
sphere center 0 0 0 radius 1 material m
EOS
"$uvt" render "$tmp/small.scene" -o "$tmp/in.ppm" --quiet || exit 1
timer=/usr/bin/time
[ -x $timer ] || timer=
run() { # NAME ARGS...: median ms over n runs, max RSS
    name=$1
    shift
    i=0
    : >"$tmp/t"
    : >"$tmp/m"
    while [ $i -lt "$n" ]; do
        a=$(date +%s%N)
        "$uvt" "$@" >/dev/null 2>&1
        b=$(date +%s%N)
        echo $(((b - a) / 1000)) >>"$tmp/t"
        if [ -n "$timer" ]; then
            $timer -f %M -o "$tmp/rss" "$uvt" "$@" >/dev/null 2>&1
            tail -n 1 "$tmp/rss" >>"$tmp/m"
        fi
        i=$((i + 1))
    done
    ms=$(sort -n "$tmp/t" | awk '{ v[NR] = $1 } END { m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2; printf "%.1f", m / 1000 }')
    rss=$(sort -n "$tmp/m" | tail -n 1 | awk '{ printf "%.1f", $1 / 1024 }')
    ir=?
    if command -v valgrind >/dev/null 2>&1; then
        ir=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null "$uvt" "$@" 2>&1 >/dev/null |
            awk '/Collected/ { printf "%.2f M", $4 / 1e6 }')
    fi
    printf '%-22s %8s ms %8s MiB %14s\n' "$name" "$ms" "${rss:-?}" "$ir"
}
printf '%-22s %11s %12s %14s   (median of %d runs, largest max RSS, instructions)\n' job "wall" "max RSS" "Ir" "$n"
run "--version" --version
run "--help" --help
run "render 64x48 .ppm" render "$tmp/small.scene" -o "$tmp/out.ppm" --quiet
run "warp .ppm -> .ppm" warp "$tmp/in.ppm" "$tmp/w.ppm" --affine 1 0.3 0 0 1 0
if "$uvt" render "$tmp/small.scene" -o "$tmp/out.png" --quiet >/dev/null 2>&1; then
    run "render 64x48 .png" render "$tmp/small.scene" -o "$tmp/out.png" --quiet
fi
