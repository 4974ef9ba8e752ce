#!/bin/sh
# examples-test.sh DIR - runs every program of examples/ built into DIR
# (make examples), each in a fresh temporary folder so that the files they
# write land there: each must exit 0 and print something. The output of
# texture_sample is checked line by line against values worked out by hand
# from the rules of include/uvtrace/image.h (the derivations are in
# examples/texture_sample.c). Prints "examples: N passed, N failed".
set -u
dir=$(cd "$1" && pwd) || exit 1
passed=0
failed=0
ok() { passed=$((passed + 1)); }
bad() { failed=$((failed + 1)); echo "examples-test: FAILED: $1"; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/uvt-examples.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT
n=0
for prog in "$dir"/*; do
    [ -f "$prog" ] && [ -x "$prog" ] || continue
    name=$(basename "$prog")
    n=$((n + 1))
    mkdir "$tmp/$name"
    if (cd "$tmp/$name" && "$prog" > out.txt 2> err.txt) && [ -s "$tmp/$name/out.txt" ]; then
        ok
    else
        bad "$name exited with an error or printed nothing: $(head -c 300 "$tmp/$name/err.txt")"
    fi
done
[ "$n" -ge 7 ] && ok || bad "only $n example programs in $dir"

# texture_sample: 4 x 2 gray image, value = 4 * stored row + column.
out="$tmp/texture_sample/out.txt"
expect() { # expect PATTERN WHY: a line of the output matches the extended regex
    grep -Eq -- "$1" "$out" 2>/dev/null && ok || bad "texture_sample: $2 (no line matching '$1')"
}
expect '\(0\.125, 0\.750\).* nearest 0  bilinear 0 ' "a texel centre is the texel"
expect '\(0\.250, 0\.750\).* nearest 1  bilinear 0\.5 ' "a column edge: nearest the right one, bilinear the mean"
expect '\(0\.500, 0\.500\).* nearest 2  bilinear 3\.5 ' "the middle: (1 + 2 + 5 + 6) / 4"
expect '\(0\.300, 0\.100\).* nearest 5  bilinear 3\.5 ' "repeat blends 0.7 (top) and 4.7 (bottom) at 0.7"
expect 'bilinear under clamp 4\.7' "clamp keeps row -1 on the bottom row"
expect '^   column +-1 +4 +6 +-8$' "floor(u W) of -0.125, 1.125, 1.625, -1.875"
expect '^   repeat +3 +0 +2 +0$' "k mod 4"
expect '^   clamp +0 +3 +3 +0$' "min(max(k, 0), 3)"
expect '^   mirror +0 +3 +1 +0$' "k mod 8 reflected"
expect 'half each: repeat 1\.5 clamp 0 mirror 0$' "bilinear at the left edge"
expect 'bilinear \(0\.5, 0\.5\): textbook 6, exact 3\.5 ' "the textbook's texel corners"
expect 'bilinear \(0\.375, 0\.5\): textbook 5\.5, exact at \(0\.5, 0\.25\) 5\.5 ' "the half-texel shift"
expect 'nearest +\(0\.3, 0\.5\): textbook 5, exact 1 ' "rows closed at the top"
expect 'nearest +\(0\.125, 0\): textbook 0, exact 4 ' "v = 0 under repeat"
expect 'nearest +\(-1e-30, 0\.75\): textbook 0, exact 3 ' "u - floor(u) rounds to 1"

# pick: the centre pixel is on the sphere (global number 0), and its record
# is the sphere's: centre (0, 0.8, 0), radius 0.8, so |point - centre| = 0.8
# and the unit normal is (point - centre) / 0.8; u = 0.25 faces +z
# (sphere.h), v = 0.5 + asin(n_y) / pi = 0.5 + asin(0.1240) / pi = 0.5396.
out="$tmp/pick/out.txt"
expect '^centre: primitive 0 \(sphere\) at t = 2\.424' "the centre ray meets the sphere first"
awk '/^centre:/ { gsub(/[(),]/, " "); for (i = 1; i <= NF; i++) { if ($i == "point") { x = $(i+1); y = $(i+2); z = $(i+3) }
     if ($i == "normal") { a = $(i+1); b = $(i+2); c = $(i+3) } if ($i == "uv") { u = $(i+1); v = $(i+2) } }
     r = sqrt(x * x + (y - 0.8) ^ 2 + z * z); d = (a - x / 0.8) ^ 2 + (b - (y - 0.8) / 0.8) ^ 2 + (c - z / 0.8) ^ 2
     ok = (r > 0.7999 && r < 0.8001 && d < 1e-7 && u == 0.25 && v > 0.5395 && v < 0.5397) }
     END { exit !ok }' "$out" && ok || bad "pick: the centre's record is not the sphere's point, normal and uv"
expect '^pixels: sphere [1-9][0-9]*, floor [1-9][0-9]*, triangle [1-9][0-9]*, nothing [1-9]' "the pick buffer finds every primitive"
n=$(grep -c '^[.SFT]\{56\}$' "$out")
[ "$n" -eq 20 ] && ok || bad "pick: the buffer is not 20 lines of 56 marks ($n)"

echo "examples: $passed passed, $failed failed"
[ $failed -eq 0 ]
