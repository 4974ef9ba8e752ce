#!/bin/sh
# tests/cli/run.sh UVTRACE - tests of the uvtrace command as a user runs it:
# help and version, usage errors (exit 2), failures (exit 1, with the exact
# file:line:column of bad scenes and OBJs), no output file on any failure,
# golden images, the uv AOV against a closed form, warps, interruption,
# thread-count independence and (with OpenImageIO) PNG/EXR round trips.
#
# Run from anywhere: `tests/cli/run.sh build/double/uvtrace` (make test-cli).
# Needs only POSIX sh, awk, od, cmp. Prints SKIP lines for what cannot run and
# closes with exactly "cli: N passed, N failed"; exits non-zero on a failure.
#
# Golden-image tolerance (tests/cli/golden/golden.pfm, made by the double
# build; the same samples in both builds, since sample positions come from an
# integer hash):
#   double build: every value within 1e-3 of the reference (the differences
#     come only from libm/compiler versions, far below one 8-bit code).
#   float build: the hit point and (u, v) carry a relative error of a few
#     UVT_REAL_EPSILON (2^-23) times the scene's size (~8), so a texture
#     lookup moves by ~64 eps * 8 * 256 texels ~ 2e-2 texels and a value by
#     at most that much times the largest texel step: tolerance 2e-2 per
#     value; besides, a ray that grazes a silhouette or a shadow edge may
#     flip between hit and miss, so up to 2 % of the values may exceed it.
set -u

suite=cli
. "$(dirname "$0")/lib.sh"
mkdir "$tmp/o"
O=$tmp/o # output folder: must stay empty after every failing run

# Under valgrind (make test-valgrind) everything is ~30x slower.
slow=${UVT_UNDER_VALGRIND:-0}

o_is_empty() { [ -z "$(ls -A "$O")" ]; }

# expect_usage NAME CMD ARGS...: exit 2, "uvtrace: " message and the hint
# for CMD ("" for the main command), and nothing written to $O.
expect_usage() {
    name=$1
    cmd=$2
    hint="try 'uvtrace${cmd:+ $cmd} --help'"
    shift 2
    if [ -n "$cmd" ]; then uvt "$cmd" "$@"; else uvt "$@"; fi
    if [ $rc -eq 2 ] && head -n 1 "$tmp/err" | grep -q '^uvtrace: .' &&
        grep -qF "$hint" "$tmp/err" && o_is_empty; then
        ok
    else
        bad "usage error '$name': exit $rc (want 2), hint \"$hint\", output folder: $(ls -A "$O")"
        rm -rf "$O" && mkdir "$O"
    fi
}

# expect_fail NAME PREFIX ARGS...: exit 1, first stderr line starts with
# "uvtrace: PREFIX", nothing written to $O.
expect_fail() {
    name=$1
    prefix=$2
    shift 2
    uvt "$@"
    first=$(head -n 1 "$tmp/err")
    case $first in
    "uvtrace: $prefix"*) prefix_ok=1 ;;
    *) prefix_ok=0 ;;
    esac
    if [ $rc -eq 1 ] && [ $prefix_ok -eq 1 ] && o_is_empty; then
        ok
    else
        bad "failure '$name': exit $rc (want 1), want 'uvtrace: $prefix...', output folder: $(ls -A "$O")"
        rm -rf "$O" && mkdir "$O"
    fi
}

# ---- help and version ---------------------------------------------------
uvt --help
if [ $rc -eq 0 ] && grep -q render "$tmp/out" && grep -q warp "$tmp/out" && grep -q info "$tmp/out"; then ok; else bad "--help"; fi
uvt --version
if [ $rc -eq 0 ] && grep -q "^uvtrace [0-9]" "$tmp/out" && grep -Eq "double|float" "$tmp/out"; then ok; else bad "--version"; fi
uvt info
if [ $rc -eq 0 ] && grep -q "precision" "$tmp/out"; then ok; else bad "info"; fi
if grep -q -E "^bvh: .*box and packet tests (avx2|sse2|portable)" "$tmp/out"; then ok; else bad "info: bvh box-test path"; fi
uvt render --help
missing=
for opt in --output --spp --threads --aov --filter --size --quiet --help color uv normal depth barycentric lod trilinear ewa default; do
    grep -qe "$opt" "$tmp/out" || missing="$missing $opt"
done
if [ $rc -eq 0 ] && [ -z "$missing" ]; then ok; else bad "render --help (exit $rc, missing:$missing)"; fi
uvt warp --help
missing=
for opt in --affine --homography --quad --size --filter --wrap --background --help --anisotropy nearest bilinear trilinear ewa repeat clamp mirror default; do
    grep -qe "$opt" "$tmp/out" || missing="$missing $opt"
done
if [ $rc -eq 0 ] && [ -z "$missing" ]; then ok; else bad "warp --help (exit $rc, missing:$missing)"; fi


# ---- usage errors: exit 2 --------------------------------------------------
G=tests/cli/golden/golden.scene
expect_usage "no command" ""
expect_usage "unknown command" "" frobnicate
expect_usage "unknown main option" "" --frobnicate
expect_usage "unknown option" render $G -o $O/x.ppm --frobnicate
expect_usage "unknown short option" render $G -o $O/x.ppm -z
expect_usage "missing -o" render $G
expect_usage "missing scene" render -o $O/x.ppm
expect_usage "two scenes" render $G $G -o $O/x.ppm
expect_usage "-o without value" render $G -o
expect_usage "--spp without value" render $G -o $O/x.ppm --spp
expect_usage "--spp 0" render $G -o $O/x.ppm --spp 0
expect_usage "--spp abc" render $G -o $O/x.ppm --spp abc
expect_usage "--spp 4x" render $G -o $O/x.ppm --spp 4x
expect_usage "--spp ''" render $G -o $O/x.ppm --spp ''
expect_usage "--spp ' 4'" render $G -o $O/x.ppm --spp ' 4'
expect_usage "--spp 99999999999" render $G -o $O/x.ppm --spp 99999999999
expect_usage "--spp 65537" render $G -o $O/x.ppm --spp 65537
expect_usage "--spp=1.5" render $G -o $O/x.ppm --spp=1.5
expect_usage "--threads -1" render $G -o $O/x.ppm --threads -1
expect_usage "--threads 99999999999999999999" render $G -o $O/x.ppm --threads 99999999999999999999
expect_usage "--size 0x5" render $G -o $O/x.ppm --size 0x5
expect_usage "--size 5x0" render $G -o $O/x.ppm --size 5x0
expect_usage "--size 800" render $G -o $O/x.ppm --size 800
expect_usage "--size 8x6x2" render $G -o $O/x.ppm --size 8x6x2
expect_usage "--size -8x6" render $G -o $O/x.ppm --size -8x6
expect_usage "--size 100000x100000" render $G -o $O/x.ppm --size 100000x100000
expect_usage "--aov bogus" render $G -o $O/x.ppm --aov bogus
expect_usage "--filter bogus" render $G -o $O/x.ppm --filter bogus
expect_usage "--filter without value" render $G -o $O/x.ppm --filter
expect_usage "--quiet=1" render $G -o $O/x.ppm --quiet=1
expect_usage "warp: no transform" warp $G $O/x.ppm
expect_usage "warp: missing OUT" warp $G --affine 1 0 0 0 1 0
expect_usage "warp: two transforms" warp in.ppm $O/x.ppm --affine 1 0 0 0 1 0 --affine 1 0 0 0 1 0
expect_usage "warp: --affine with 3 values" warp in.ppm $O/x.ppm --affine 1 0 0
expect_usage "warp: --affine nan" warp in.ppm $O/x.ppm --affine 1 0 0 0 1 nan
expect_usage "warp: --affine 1e999" warp in.ppm $O/x.ppm --affine 1 0 0 0 1e999 0
expect_usage "warp: --affine junk" warp in.ppm $O/x.ppm --affine 1 0 0 0 1 0.5x
expect_usage "warp: singular --affine" warp in.ppm $O/x.ppm --affine 1 2 0 2 4 0
expect_usage "warp: --homography with 8 values" warp in.ppm $O/x.ppm --homography 1 0 0 0 1 0 0 1
expect_usage "warp: --quad with 7 values" warp in.ppm $O/x.ppm --quad 0 0 1 0 1 1 0
expect_usage "warp: degenerate --quad" warp in.ppm $O/x.ppm --quad 0 0 0 0 0 0 0 0
expect_usage "warp: --quad on a line" warp in.ppm $O/x.ppm --quad 0 0 1 1 2 2 3 3
expect_usage "warp: --filter cubic" warp in.ppm $O/x.ppm --affine 1 0 0 0 1 0 --filter cubic
expect_usage "warp: --anisotropy 0.5" warp in.ppm $O/x.ppm --affine 1 0 0 0 1 0 --filter ewa --anisotropy 0.5
expect_usage "warp: --anisotropy 65" warp in.ppm $O/x.ppm --affine 1 0 0 0 1 0 --filter ewa --anisotropy 65
expect_usage "warp: --anisotropy nan" warp in.ppm $O/x.ppm --affine 1 0 0 0 1 0 --filter ewa --anisotropy nan
expect_usage "warp: --wrap bogus" warp in.ppm $O/x.ppm --affine 1 0 0 0 1 0 --wrap bogus
expect_usage "warp: --background 2 values" warp in.ppm $O/x.ppm --affine 1 0 0 0 1 0 --background 1 2
expect_usage "warp: --size 0x5" warp in.ppm $O/x.ppm --affine 1 0 0 0 1 0 --size 0x5
expect_usage "info: argument" info extra

# ---- failures: exit 1, file:line:column ---------------------------------------
# Bad scenes, written here; run from $tmp so the paths in messages are short.
S=$tmp/s
mkdir "$S"
cat >"$S/tex.ppm" <<'EOF'
P6
2 1
255
EOF
printf '\377\000\000\000\000\377' >>"$S/tex.ppm"
hdr='camera eye 0 0 5 look_at 0 0 0 size 8 6
material m color 1 1 1'
printf '%s\ncamra eye 0 0 5\n' "$hdr" >"$S/keyword.scene"                         # 3:1
printf 'camera eye 0 0 look_at 0 0 -1 size 8 6\n' >"$S/count.scene"               # 1:8
printf '%s\nsphere center 0 0 nan radius 1 material m\n' "$hdr" >"$S/nan.scene"    # 3:19
printf '%s\nsphere center 0 0 0 radius 1e999 material m\n' "$hdr" >"$S/huge.scene" # 3:28
printf '%s\nsphere center 0 0 0 radius -1 material m\n' "$hdr" >"$S/neg.scene"     # 3:28
printf '%s\ntexture t "nope.ppm"\n' "$hdr" >"$S/notex.scene"                       # 3:11
printf '%s\nmesh "nope.obj" material m\n' "$hdr" >"$S/noobj.scene"                 # 3:6
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\n# a face with a vertex that is not there\nf 1 2 4\n' >"$S/bad.obj" # 5:7
printf '%s\nmesh "bad.obj" material m\n' "$hdr" >"$S/badobj.scene"
printf '%s\nsphere center 0 0 0 radius 1 material m\n' "$hdr" >"$S/good.scene"
cd "$S" || exit 1
expect_fail "unknown keyword" "keyword.scene:3:1: " render keyword.scene -o $O/x.ppm
expect_fail "wrong count" "count.scene:1:8: " render count.scene -o $O/x.ppm
expect_fail "nan" "nan.scene:3:19: " render nan.scene -o $O/x.ppm
expect_fail "1e999" "huge.scene:3:28: " render huge.scene -o $O/x.ppm
expect_fail "negative radius" "neg.scene:3:28: " render neg.scene -o $O/x.ppm
expect_fail "missing texture" "notex.scene:3:11: " render notex.scene -o $O/x.ppm
expect_fail "missing OBJ" "noobj.scene:3:6: " render noobj.scene -o $O/x.ppm
expect_fail "bad OBJ index" "bad.obj:5:7: " render badobj.scene -o $O/x.ppm
expect_fail "missing scene file" "nope.scene" render nope.scene -o $O/x.ppm
expect_fail "output folder missing" "$O/nope/x.ppm" render good.scene -o $O/nope/x.ppm
expect_fail "unknown output extension" "$O/x.xyz" render good.scene -o $O/x.xyz
if [ $oiio -eq 0 ]; then
    expect_fail "PNG without OpenImageIO" "$O/x.png" render good.scene -o $O/x.png
    if grep -q "OpenImageIO" "$tmp/err"; then ok; else bad "PNG without OpenImageIO: message names OpenImageIO"; fi
fi
expect_fail "warp: missing input" "nope.ppm" warp nope.ppm $O/x.ppm --affine 1 0 0 0 1 0
expect_fail "warp: unwritable output" "$O/nope/x.ppm" warp tex.ppm $O/nope/x.ppm --affine 1 0 0 0 1 0
# A failed render leaves an existing output byte-identical.
printf 'precious\n' >"$tmp/keep.ppm"
cp "$tmp/keep.ppm" "$tmp/keep.orig"
uvt render nan.scene -o "$tmp/keep.ppm"
if [ $rc -eq 1 ] && cmp -s "$tmp/keep.ppm" "$tmp/keep.orig"; then ok; else bad "existing output kept after a failed render"; fi
uvt render good.scene -o $O/ok.ppm --quiet
if [ $rc -eq 0 ] && [ -s $O/ok.ppm ] && [ ! -s "$tmp/err" ]; then ok; else bad "a good scene renders, --quiet is quiet"; fi
uvt render good.scene -o $O/ok.ppm --size 5x3
if [ $rc -eq 0 ] && [ "$(head -c 11 $O/ok.ppm | tr '\n' ' ')" = "P6 5 3 255 " ] && grep -q "5x3" "$tmp/err"; then
    ok
else
    bad "--size 5x3 and the summary line"
fi
rm -f $O/ok.ppm
cd "$ROOT" || exit 1

# ---- helpers to read images ------------------------------------------------------
# pfm_values FILE: one float a line, rows top to bottom (PFM stores them
# bottom to top), after checking the header is "PF W H -1" (little-endian,
# read with od in the host's order: x86 and ARM are little-endian).
pfm_values() {
    awk 'NR <= 3' "$1" >"$tmp/hdr"
    set -- "$1" "$(wc -c <"$tmp/hdr")" "$(awk 'NR == 2 {print $2}' "$tmp/hdr")" "$(awk 'NR == 2 {print $1}' "$tmp/hdr")"
    od -An -v -tf4 -j "$2" "$1" | awk -v h="$3" -v w="$4" '
        { for (i = 1; i <= NF; i++) v[n++] = $i }
        END { row = 3 * w; for (y = h - 1; y >= 0; y--) for (k = 0; k < row; k++) print v[y * row + k] }'
}
# ppm_bytes FILE: one byte value a line, after a "P6 W H 255" header of 3 lines.
ppm_bytes() {
    hdrlen=$(awk 'NR <= 3' "$1" | wc -c)
    od -An -v -tu1 -j "$hdrlen" "$1" | awk '{ for (i = 1; i <= NF; i++) print $i }'
}
# compare_values A B TOL MAXFRAC: prints "max=<max abs diff> over=<count>";
# succeeds when both have the same count and at most MAXFRAC of the values
# differ by more than TOL.
compare_values() {
    paste "$1" "$2" | awk -v tol="$3" -v frac="$4" '
        { n++; d = $1 - $2; if (d < 0) d = -d; if (d > max) max = d; if (d > tol) over++;
          if (NF != 2) bad = 1 }
        END { printf "max=%.3g over=%d of %d\n", max, over, n; exit (bad || n == 0 || over > frac * n) }'
}

# ---- golden image ------------------------------------------------------------------
if "$UVT" info | grep -q "float"; then
    tol=2e-2 frac=0.02 prec=float
else
    tol=1e-3 frac=0 prec=double
fi
uvt render $G -o "$tmp/g.pfm" --spp 4 --quiet
if [ $rc -eq 0 ]; then
    pfm_values tests/cli/golden/golden.pfm >"$tmp/g_ref.txt"
    pfm_values "$tmp/g.pfm" >"$tmp/g_got.txt"
    if res=$(compare_values "$tmp/g_ref.txt" "$tmp/g_got.txt" $tol $frac); then
        ok
        echo "golden ($prec): $res (tolerance $tol, at most $frac over)"
    else
        bad "golden image ($prec): $res (tolerance $tol, at most $frac over)"
    fi
else
    bad "golden render exit $rc"
fi

# ---- the uv AOV of a sphere against the closed form ---------------------------------
# Camera at (0, 0, 4) looking at a unit sphere at the origin, vfov 40, 65 x 49
# (odd, so the centre pixel's centre is the image centre). For pixel (i, j)
# the ray direction (render.h) is w + (2 px / W - 1) h a r + (1 - 2 py / H) h s
# with w = -z, r = +x, s = +y, h = tan 20 deg, a = W / H; the hit of
# |e + t d| = 1 and the sphere map (uvtrace.h CONVENTIONS 3) give (u, v).
cat >"$tmp/uvs.scene" <<'EOF'
camera eye 0 0 4 look_at 0 0 0 up 0 1 0 fov 40 size 65 49
material m color 1 1 1
sphere center 0 0 0 radius 1 material m
EOF
awk 'BEGIN {
    W = 65; H = 49; pi = atan2(0, -1); h = sin(pi / 9) / cos(pi / 9); a = W / H
    for (j = 0; j < H; j++) for (i = 0; i < W; i++) {
        dx = (2 * (i + 0.5) / W - 1) * h * a; dy = (1 - 2 * (j + 0.5) / H) * h; dz = -1
        n = sqrt(dx * dx + dy * dy + dz * dz); dx /= n; dy /= n; dz /= n
        b = 4 * dz; c = 16 - 1; disc = b * b - c          # |(0,0,4) + t d|^2 = 1
        if (disc < 0.02) { print "skip"; print "skip"; print "skip"; continue }  # misses and grazing
        t = -b - sqrt(disc); x = t * dx; y = t * dy; z = 4 + t * dz
        u = (atan2(-z, x) + pi) / (2 * pi); if (u >= 1) u = 0
        v = atan2(sqrt(x * x + z * z), -y) / pi
        print u; print v; print 0 }
}' >"$tmp/uv_ref.txt"
uvt render "$tmp/uvs.scene" -o "$tmp/uv.pfm" --aov uv --quiet
if [ $rc -eq 0 ]; then
    pfm_values "$tmp/uv.pfm" >"$tmp/uv_got.txt"
    paste "$tmp/uv_ref.txt" "$tmp/uv_got.txt" | grep -v skip >"$tmp/uv_pairs.txt"
    # u, v are exact to ~1e-15 in double; 1e-5 covers the float build.
    res=$(awk '{ d = $1 - $2; if (d < 0) d = -d; if (d > m) m = d; n++ } END { printf "max=%.3g of %d", m, n; exit (n < 1000 || m > 1e-5) }' "$tmp/uv_pairs.txt") &&
        ok || bad "uv AOV vs closed form: $res"
    echo "uv AOV vs closed form: $res"
    # Centre pixel (32, 24): the ray hits (0, 0, 1): u = 0.25, v = 0.5.
    centre=$(sed -n "$(((24 * 65 + 32) * 3 + 1)),+1p" "$tmp/uv_got.txt" | tr '\n' ' ')
    case $centre in
    "0.25 0.5 "|"2.5000000e-01 5.0000000e-01 ") ok ;;
    *) if echo "$centre" | awk '{ exit !(($1 - 0.25)^2 < 1e-12 && ($2 - 0.5)^2 < 1e-12) }'; then ok; else bad "uv at the centre pixel: $centre (want 0.25 0.5)"; fi ;;
    esac
else
    bad "uv AOV render exit $rc"
fi
# 8-bit: the data AOVs are written raw, red = round(255 u).
uvt render "$tmp/uvs.scene" -o "$tmp/uv.ppm" --aov uv --quiet
if [ $rc -eq 0 ]; then
    ppm_bytes "$tmp/uv.ppm" >"$tmp/uv_bytes.txt"
    res=$(paste "$tmp/uv_ref.txt" "$tmp/uv_bytes.txt" | grep -v skip |
        awk '{ d = 255 * $1 - $2; if (d < 0) d = -d; if (d > m) m = d; n++ } END { printf "max=%.3g codes", m; exit (n < 1000 || m > 0.5 + 1e-3) }') &&
        ok || bad "uv AOV in 8 bits is raw (red = round(255 u)): $res"
else
    bad "uv AOV .ppm exit $rc"
fi
# depth in 8 bits: normalized by the largest depth of a pixel centre, so the
# nearest point (0, 0, 1), at distance 3, is 255 * 3 / max t.
tmax=$(awk 'BEGIN {
    W = 65; H = 49; pi = atan2(0, -1); h = sin(pi / 9) / cos(pi / 9); a = W / H
    for (j = 0; j < H; j++) for (i = 0; i < W; i++) {
        dx = (2 * (i + 0.5) / W - 1) * h * a; dy = (1 - 2 * (j + 0.5) / H) * h; dz = -1
        n = sqrt(dx * dx + dy * dy + dz * dz); dz /= n
        disc = 16 * dz * dz - 15
        if (disc >= 0) { t = -4 * dz - sqrt(disc); if (t > m) m = t } }
    printf "%.17g", m }')
want=$(awk -v m="$tmax" 'BEGIN { printf "%d", 255 * 3 / m + 0.5 }')
uvt render "$tmp/uvs.scene" -o "$tmp/depth.ppm" --aov depth --quiet
if [ $rc -eq 0 ]; then
    c=$(ppm_bytes "$tmp/depth.ppm" | sed -n "$(((24 * 65 + 32) * 3 + 1))p")
    if [ "$c" -ge $((want - 1)) ] && [ "$c" -le $((want + 1)) ]; then ok; else bad "depth AOV centre code $c (want $want = 255 * 3 / $tmax)"; fi
else
    bad "depth AOV exit $rc"
fi

# ---- --filter and the lod AOV (issue 9) ------------------------------------------------------
# Bilinear everywhere: level 0 everywhere. Trilinear: the minified textures
# of the golden scene read levels above 0, never below, never NaN; the
# filtered colour differs from the scene's own.
uvt render $G -o "$tmp/lod_bil.pfm" --aov lod --filter bilinear --quiet
rc1=$rc
uvt render $G -o "$tmp/lod_tri.pfm" --aov lod --filter trilinear --quiet
if [ $rc1 -eq 0 ] && [ $rc -eq 0 ]; then
    res=$(pfm_values "$tmp/lod_bil.pfm" | awk '{ if ($1 != 0) nz++ } END { printf "%d non-zero", nz; exit (nz != 0) }') &&
        ok || bad "lod AOV with --filter bilinear is 0: $res"
    res=$(pfm_values "$tmp/lod_tri.pfm" | awk '{ if (!($1 >= 0 && $1 < 12)) badv++; if ($1 > 1) up++; n++ }
        END { printf "%d above level 1, %d out of range, of %d", up, badv, n; exit (badv > 0 || up < 100) }') &&
        ok || bad "lod AOV with --filter trilinear: $res"
else
    bad "lod AOV renders exit $rc1 $rc"
fi
uvt render $G -o "$tmp/ewa.pfm" --spp 4 --filter ewa --quiet
if [ $rc -eq 0 ] && ! cmp -s "$tmp/ewa.pfm" tests/cli/golden/golden.pfm; then ok; else bad "--filter ewa renders (exit $rc) and changes the picture"; fi
uvt render $G -o "$tmp/lod.ppm" --aov lod --filter ewa --quiet
if [ $rc -eq 0 ] && [ -s "$tmp/lod.ppm" ]; then ok; else bad "lod AOV to an 8-bit file (exit $rc)"; fi

# ---- threads -------------------------------------------------------------------------------
uvt render $G -o "$tmp/t1.pfm" --spp 4 --threads 1 --quiet
rc1=$rc
uvt render $G -o "$tmp/t3.pfm" --spp 4 --threads 3 --quiet
if [ $rc1 -eq 0 ] && [ $rc -eq 0 ] && cmp -s "$tmp/t1.pfm" "$tmp/t3.pfm"; then ok; else bad "--threads 1 and 3 give identical bytes"; fi

# ---- warp -------------------------------------------------------------------------------
# The input: the golden scene as an 8-bit PPM (64 x 48).
uvt render $G -o "$tmp/in.ppm" --spp 4 --quiet
uvt warp "$tmp/in.ppm" "$tmp/id.ppm" --affine 1 0 0 0 1 0
if [ $rc -eq 0 ] && cmp -s "$tmp/in.ppm" "$tmp/id.ppm"; then ok; else bad "warp: identity affine reproduces the input"; fi
uvt warp "$tmp/in.ppm" "$tmp/idn.ppm" --affine 1 0 0 0 1 0 --filter nearest
if [ $rc -eq 0 ] && cmp -s "$tmp/in.ppm" "$tmp/idn.ppm"; then ok; else bad "warp: identity affine, nearest"; fi
uvt warp "$tmp/in.ppm" "$tmp/idq.ppm" --quad 0 0 64 0 64 48 0 48
if [ $rc -eq 0 ] && cmp -s "$tmp/in.ppm" "$tmp/idq.ppm"; then ok; else bad "warp: --quad of the whole image is the identity"; fi
uvt warp "$tmp/in.ppm" "$tmp/idh.ppm" --homography 2 0 0 0 2 0 0 0 2
if [ $rc -eq 0 ] && cmp -s "$tmp/in.ppm" "$tmp/idh.ppm"; then ok; else bad "warp: homography 2 I is the identity"; fi
# A mirror: x' = 64 - x. Output pixel i comes from input pixel 63 - i.
uvt warp "$tmp/in.ppm" "$tmp/mirror.ppm" --affine -1 0 64 0 1 0 --filter nearest
if [ $rc -eq 0 ]; then
    ppm_bytes "$tmp/in.ppm" | awk '{ v[n++] = $1 } END { for (y = 0; y < 48; y++) for (x = 0; x < 64; x++) for (c = 0; c < 3; c++) print v[(y * 64 + 63 - x) * 3 + c] }' >"$tmp/mirror_ref.txt"
    ppm_bytes "$tmp/mirror.ppm" >"$tmp/mirror_got.txt"
    if cmp -s "$tmp/mirror_ref.txt" "$tmp/mirror_got.txt"; then ok; else bad "warp: mirror affine"; fi
else
    bad "warp: mirror exit $rc"
fi
# A translation by (+10, +5) into a 20 x 10 output: output (x, y) = input
# (x - 10, y - 5); output pixel (15, 7) is input pixel (5, 2), and output
# pixel (2, 2) has no preimage inside the input: the background 1 0 0.
uvt warp "$tmp/in.ppm" "$tmp/shift.ppm" --affine 1 0 10 0 1 5 --size 20x10 --filter nearest --wrap clamp --background 1 0 0
if [ $rc -eq 0 ]; then
    ppm_bytes "$tmp/in.ppm" >"$tmp/in_bytes.txt"
    ppm_bytes "$tmp/shift.ppm" >"$tmp/shift_bytes.txt"
    want=$(sed -n "$(((2 * 64 + 5) * 3 + 1)),+2p" "$tmp/in_bytes.txt" | tr '\n' ' ')
    got=$(sed -n "$(((7 * 20 + 15) * 3 + 1)),+2p" "$tmp/shift_bytes.txt" | tr '\n' ' ')
    bg=$(sed -n "$(((2 * 20 + 2) * 3 + 1)),+2p" "$tmp/shift_bytes.txt" | tr '\n' ' ')
    if [ "$want" = "$got" ] && [ "$bg" = "255 0 0 " ]; then ok; else bad "warp: translation (got '$got' want '$want', background '$bg')"; fi
else
    bad "warp: translation exit $rc"
fi
# A filtered shrink: a 64 x 64 checker of 2-pixel squares (8-bit data,
# --raw), shrunk 4 times with --filter ewa and trilinear, is its mean grey,
# 0.5 -> byte 127 or 128 everywhere; nearest keeps only one colour of it.
{
    printf 'P5\n64 64\n255\n'
    for y in $(seq 0 63); do
        for x in $(seq 0 15); do
            if [ $(((y / 2) % 2)) -eq 0 ]; then printf '\000\000\377\377'; else printf '\377\377\000\000'; fi
        done
    done
} >"$tmp/chk.pgm"
for f in ewa trilinear; do
    uvt warp "$tmp/chk.pgm" "$tmp/chk_$f.pgm" --affine 0.25 0 0 0 0.25 0 --size 16x16 --filter $f --wrap repeat --raw
    if [ $rc -eq 0 ] && [ "$(ppm_bytes "$tmp/chk_$f.pgm" | awk '$1 < 127 || $1 > 128' | wc -l)" -eq 0 ] &&
        [ "$(ppm_bytes "$tmp/chk_$f.pgm" | wc -l)" -eq 256 ]; then ok; else bad "warp: --filter $f shrinks a checker to grey (exit $rc)"; fi
done
uvt warp "$tmp/chk.pgm" "$tmp/chk_n.pgm" --affine 0.25 0 0 0 0.25 0 --size 16x16 --filter nearest --wrap repeat --raw
if [ $rc -eq 0 ] && [ "$(ppm_bytes "$tmp/chk_n.pgm" | awk '$1 > 0 && $1 < 255' | wc -l)" -eq 0 ]; then ok; else bad "warp: nearest shrink aliases"; fi
# The identity through a filtered warp is the bilinear identity, bit for bit.
uvt warp "$tmp/in.ppm" "$tmp/ide.ppm" --affine 1 0 0 0 1 0 --filter ewa --anisotropy 4
if [ $rc -eq 0 ] && cmp -s "$tmp/in.ppm" "$tmp/ide.ppm"; then ok; else bad "warp: identity affine, ewa"; fi

# ---- interruption ----------------------------------------------------------------------------
# A render of some 10 s is started in the background; once its signal
# handlers are in place (read from /proc/PID/status where there is one: a
# signal that arrives while the program is still being loaded would take its
# default action, and a background job starts with SIGINT ignored) and 0.3 s
# later, it gets the signal. It must stop with exit 1, say "interrupted" and
# write nothing.
handlers_ready() { # PID: are SIGINT and SIGTERM caught? (SIGTERM, bit 14, is installed last)
    [ -r "/proc/$1/status" ] || return 1
    # Until the exec, PID is a copy of this shell, which catches INT and TERM.
    tr '\000' ' ' <"/proc/$1/cmdline" | grep -q ' render .*big\.ppm' || return 1
    awk '/^SigCgt:/ { d = substr($2, length($2) - 3, 1); v = index("0123456789abcdef", tolower(d)) - 1
                      exit !(int(v / 4) % 2 == 1) }' "/proc/$1/status"
}
# Under valgrind the handlers of valgrind itself show up at once, so there is
# no telling when uvtrace's own are in place: the interruption tests run in
# the native and sanitizer builds only.
waits=200 delay=0.3
sigs="INT TERM HUP"
if [ "$slow" = 1 ]; then
    echo "SKIP interruption tests under valgrind (run natively and under ASan)"
    sigs=""
fi
for sig in $sigs; do
    "$UVT" render examples/scenes/demo.scene -o "$O/big.ppm" --size 1200x900 --spp 16 --threads 2 --quiet \
        >"$tmp/out" 2>"$tmp/err" &
    pid=$!
    n=0
    if [ -r /proc/self/status ]; then
        while [ $n -lt $waits ] && ! handlers_ready $pid; do sleep 0.05; n=$((n + 1)); done
    else
        sleep 1
    fi
    sleep $delay
    kill -$sig $pid 2>/dev/null
    # The render checks the flag before each 32 x 32 tile: give it 10 s.
    n=0
    while [ $n -lt 100 ] && kill -0 $pid 2>/dev/null; do sleep 0.1; n=$((n + 1)); done
    kill -KILL $pid 2>/dev/null
    wait $pid
    rc=$?
    if [ $rc -eq 1 ] && grep -q "interrupted" "$tmp/err" && o_is_empty; then
        ok
    else
        bad "SIG$sig during a render: exit $rc (want 1), 'interrupted', no output ($(ls -A "$O"))"
        rm -rf "$O" && mkdir "$O"
    fi
done

# ---- nothing lost: a read-only destination and a full disk ---------------------------------
# An existing output file must be left byte for byte as it was, and no
# temporary file may stay behind, when the output cannot be written.
# lost_check NAME DIR: DIR/out.ppm still holds "keep me", DIR has no other file.
lost_check() {
    if [ $rc -eq 1 ] && [ "$(cat "$2/out.ppm" 2>/dev/null)" = "keep me" ] &&
        [ "$(ls -A "$2")" = "out.ppm" ] && head -n 1 "$tmp/err" | grep -q '^uvtrace: '; then
        ok
    else
        bad "$1: exit $rc (want 1), out.ppm '$(cat "$2/out.ppm" 2>/dev/null)', folder: $(ls -A "$2" | tr '\n' ' ')"
    fi
}
# Read-only folder. Root ignores permission bits, so as root the render runs
# as the unprivileged user 65534 (setpriv, util-linux), which can read the
# repository and the build but not write the folder.
ro=$(mktemp -d) && chmod 755 "$ro" && echo "keep me" >"$ro/out.ppm" && chmod 555 "$ro"
if [ "$(id -u)" -ne 0 ]; then
    uvt render $G -o "$ro/out.ppm" --quiet
    lost_check "read-only destination" "$ro"
elif command -v setpriv >/dev/null 2>&1 && setpriv --reuid=65534 --regid=65534 --clear-groups true 2>/dev/null &&
    setpriv --reuid=65534 --regid=65534 --clear-groups test -r "$G" -a -x "$UVT"; then
    setpriv --reuid=65534 --regid=65534 --clear-groups "$UVT" render $G -o "$ro/out.ppm" --quiet \
        >"$tmp/out" 2>"$tmp/err"
    rc=$?
    lost_check "read-only destination (as user 65534)" "$ro"
else
    skip "read-only destination: running as root without setpriv, or the files are not readable by user 65534"
fi
chmod 755 "$ro" && rm -rf "$ro"
# Full disk: a 64 KiB tmpfs (as root, where mounting is allowed) and an output
# of 640 x 480 x 3 bytes that cannot fit.
full=$(mktemp -d)
if [ "$(id -u)" -eq 0 ] && mount -t tmpfs -o size=64k uvtrace-full "$full" 2>/dev/null; then
    echo "keep me" >"$full/out.ppm"
    uvt render $G -o "$full/out.ppm" --size 640x480 --quiet
    lost_check "full disk" "$full"
    umount "$full"
else
    skip "full disk: needs root and a tmpfs mount"
fi
rmdir "$full" 2>/dev/null

# ---- OpenImageIO round trips ----------------------------------------------------------------
if [ $oiio -eq 1 ]; then
    uvt render $G -o "$tmp/g.png" --spp 4 --quiet
    rc_png=$rc
    uvt render $G -o "$tmp/g.exr" --spp 4 --quiet
    rc_exr=$rc
    if [ $rc_png -eq 0 ] && [ "$(od -An -tx1 -N4 "$tmp/g.png" | tr -d ' ')" = "89504e47" ] &&
        [ $rc_exr -eq 0 ] && [ "$(od -An -tx1 -N4 "$tmp/g.exr" | tr -d ' ')" = "762f3101" ]; then
        ok
    else
        bad "render to .png and .exr"
    fi
    # warp reads the PNG: identity to PPM gives the same codes as rendering to PPM.
    uvt warp "$tmp/g.png" "$tmp/g_png.ppm" --affine 1 0 0 0 1 0 --filter nearest
    if [ $rc -eq 0 ] && cmp -s "$tmp/g_png.ppm" "$tmp/in.ppm"; then ok; else bad "warp reads .png: same codes as .ppm"; fi
    # and the EXR: identity to PFM gives the same floats as rendering to PFM.
    uvt warp "$tmp/g.exr" "$tmp/g_exr.pfm" --affine 1 0 0 0 1 0 --filter nearest
    if [ $rc -eq 0 ] && cmp -s "$tmp/g_exr.pfm" "$tmp/g.pfm"; then ok; else bad "warp reads .exr: same floats as .pfm"; fi
    # Coverage alpha (render.h, README): the data AOVs get an alpha channel in
    # .exr and .png (the fraction of samples that hit: 0 at a miss, 1 inside),
    # the colour AOV and .pfm stay RGB, and tiles assemble with their alpha.
    # The channels are read with OpenImageIO's own tools, where installed.
    if command -v oiiotool >/dev/null 2>&1; then
        uvt render $G -o "$tmp/uv.exr" --aov uv --spp 4 --quiet
        r1=$rc
        uvt render $G -o "$tmp/uv.png" --aov uv --spp 4 --quiet
        r2=$rc
        uvt render $G -o "$tmp/uv.pfm" --aov uv --spp 4 --quiet
        r3=$rc
        if [ $r1 -eq 0 ] && [ $r2 -eq 0 ] && [ $r3 -eq 0 ] &&
            oiiotool --info "$tmp/uv.exr" | grep -q "4 channel" &&
            oiiotool --info "$tmp/uv.png" | grep -q "4 channel" &&
            oiiotool --info "$tmp/g.exr" | grep -q "3 channel" &&
            [ "$(head -c 2 "$tmp/uv.pfm")" = "PF" ] &&
            oiiotool "$tmp/uv.exr" --ch A --printstats 2>/dev/null | grep -q "Stats Min: 0.000000 (float)" &&
            oiiotool "$tmp/uv.exr" --ch A --printstats 2>/dev/null | grep -q "Stats Max: 1.000000 (float)"; then
            ok
        else
            bad "--aov uv: an alpha channel (coverage 0..1) in .exr and .png, none in .pfm or for color"
        fi
        uvt render $G -o "$tmp/uv_1.exr" --aov uv --spp 4 --quiet --tile 1/2
        r1=$rc
        uvt render $G -o "$tmp/uv_2.exr" --aov uv --spp 4 --quiet --tile 2/2
        r2=$rc
        uvt assemble -o "$tmp/uv_all.exr" "$tmp/uv_1.exr" "$tmp/uv_2.exr" --quiet
        if [ $r1 -eq 0 ] && [ $r2 -eq 0 ] && [ $rc -eq 0 ] &&
            oiiotool --info "$tmp/uv_all.exr" | grep -q "4 channel" &&
            oiiotool "$tmp/uv_all.exr" "$tmp/uv.exr" --diff >/dev/null 2>&1; then
            ok
        else
            bad "--aov uv in two tiles assembles to the whole render, alpha included (rc $r1 $r2 $rc)"
        fi
    else
        skip "coverage alpha in .exr/.png: oiiotool not installed to read the channels"
    fi
else
    skip "OpenImageIO round trips (.png, .exr): this build has no OpenImageIO"
fi

# ---- inputs that are not regular files (issue 10) -------------------------------------------
# A FIFO, a socket, a device (/dev/zero, /dev/urandom, /dev/null behind any
# name) as a scene, a mesh, a texture or a warp input: refused before
# anything is read (a FIFO would block, /dev/zero never ends), exit 1, the
# file named. Each run is under `timeout` so that a regression hangs
# nothing: exit 124 is a failure.
N=$tmp/nonreg
mkdir "$N"
cp "$S/tex.ppm" "$N/tex.ppm"
mkfifo "$N/fifo.ppm" "$N/fifo.scene" "$N/fifo.obj" "$N/fifo.png"
ln -s /dev/zero "$N/zero.ppm"
ln -s /dev/zero "$N/zero.scene"
ln -s /dev/zero "$N/zero.obj"
ln -s /dev/zero "$N/zero.png"
ln -s /dev/urandom "$N/urandom.png"
ln -s /dev/urandom "$N/urandom.exr"
ln -s /dev/null "$N/null.ppm"
have_sock=0
if command -v python3 >/dev/null 2>&1 &&
    python3 -c 'import socket, sys; socket.socket(socket.AF_UNIX).bind(sys.argv[1])' "$N/sock.ppm" 2>/dev/null; then
    have_sock=1
    ln -s sock.ppm "$N/sock.scene"
fi
# expect_refused NAME PREFIX KIND ARGS...: exit 1 within the timeout, first
# line "uvtrace: PREFIX...", mentions "not a regular file (KIND)", $O empty.
expect_refused() {
    name=$1 prefix=$2 kind=$3
    shift 3
    timeout 60 "$UVT" "$@" >"$tmp/out" 2>"$tmp/err"
    rc=$?
    first=$(head -n 1 "$tmp/err")
    case $first in
    "uvtrace: $prefix"*"not a regular file ($kind)"*) prefix_ok=1 ;;
    *) prefix_ok=0 ;;
    esac
    if [ $rc -eq 1 ] && [ $prefix_ok -eq 1 ] && o_is_empty; then
        ok
    else
        bad "refused input '$name': exit $rc (want 1; 124 = hung), want 'uvtrace: $prefix... not a regular file ($kind)', output folder: $(ls -A "$O")"
        rm -rf "$O" && mkdir "$O"
    fi
}
cd "$N" || exit 1
for k in fifo zero; do
    kind="a FIFO"
    [ $k = zero ] && kind="a character device"
    printf '%s\ntexture t "%s.ppm"\n' "$hdr" $k >"t$k.scene"
    printf '%s\nmesh "%s.obj" material m\n' "$hdr" $k >"m$k.scene"
    expect_refused "scene: $k" "$k.scene: " "$kind" render $k.scene -o $O/x.ppm
    expect_refused "texture: $k" "t$k.scene:3:11: " "$kind" render t$k.scene -o $O/x.ppm
    expect_refused "mesh: $k" "m$k.scene:3:6: " "$kind" render m$k.scene -o $O/x.ppm
    expect_refused "warp input: $k.ppm" "$k.ppm: " "$kind" warp $k.ppm $O/x.ppm --affine 1 0 0 0 1 0
    expect_refused "warp input: $k.png" "$k.png: " "$kind" warp $k.png $O/x.ppm --affine 1 0 0 0 1 0
done
expect_refused "warp input: /dev/urandom as .png" "urandom.png: " "a character device" warp urandom.png $O/x.ppm --affine 1 0 0 0 1 0
expect_refused "warp input: /dev/urandom as .exr" "urandom.exr: " "a character device" warp urandom.exr $O/x.pfm --affine 1 0 0 0 1 0
expect_refused "warp input: /dev/null as .ppm" "null.ppm: " "a character device" warp null.ppm $O/x.ppm --affine 1 0 0 0 1 0
if [ $have_sock -eq 1 ]; then
    expect_refused "warp input: a socket" "sock.ppm: " "a socket" warp sock.ppm $O/x.ppm --affine 1 0 0 0 1 0
    expect_refused "scene: a socket" "sock.scene: " "a socket" render sock.scene -o $O/x.ppm
else
    skip "socket inputs: python3 cannot make a UNIX socket here"
fi

# ---- damaged images, NaN texels, format limits (issue 10) ------------------------------------
if [ $oiio -eq 1 ]; then
    # A JPEG cut in half: libjpeg would finish it in grey ("Premature end").
    uvt render "$ROOT/$G" -o "$N/whole.jpg" --size 256x192 --quiet
    size=$(wc -c <"$N/whole.jpg")
    head -c $((size / 2)) "$N/whole.jpg" >"$N/half.jpg"
    expect_fail "truncated JPEG" "half.jpg: " warp half.jpg $O/x.ppm --affine 1 0 0 0 1 0
    if grep -q "damaged or missing data" "$tmp/err"; then ok; else bad "truncated JPEG: message says damaged or missing data"; fi
    printf '%s\ntexture t "half.jpg"\nsphere center 0 0 0 radius 1 material m\n' "$hdr" >"thalf.scene"
    expect_fail "truncated JPEG as a texture" "thalf.scene:3:11: " render thalf.scene -o $O/x.ppm
    # A NaN texel in an EXR (a PFM made by hand, converted by oiiotool): the
    # PFM rule, rejected with its position.
    if command -v oiiotool >/dev/null 2>&1; then
        { printf 'PF\n2 1\n-1.0\n'; printf '\000\000\200\077\000\000\200\077\000\000\200\077'; printf '\000\000\200\077\000\000\300\177\000\000\200\077'; } >"$N/nan.pfm"
        if oiiotool "$N/nan.pfm" -d float -o "$N/nan.exr" >/dev/null 2>&1; then
            expect_fail "NaN texel in an EXR" "nan.exr: texel (1, 0) channel 1 is NaN" warp nan.exr $O/x.pfm --affine 1 0 0 0 1 0
        else
            skip "NaN in EXR: oiiotool cannot convert the PFM"
        fi
    else
        skip "NaN in EXR: no oiiotool (make deps)"
    fi
    # JPEG's 65500 pixels a side: known before the render (which would take
    # minutes at this size), so the refusal is immediate.
    timeout 60 "$UVT" render "$ROOT/$G" -o "$O/x.jpg" --size 65501x1000 --quiet >"$tmp/out" 2>"$tmp/err"
    rc=$?
    if [ $rc -eq 1 ] && grep -q "JPEG images are at most 65500 pixels" "$tmp/err" && o_is_empty; then ok; else bad "JPEG size limit before the render: exit $rc (want 1)"; fi
    uvt warp tex.ppm "$O/x.jpg" --affine 1 0 0 0 1 0 --size 65501x1
    if [ $rc -eq 1 ] && grep -q "JPEG images are at most 65500 pixels" "$tmp/err" && o_is_empty; then ok; else bad "JPEG size limit before the warp: exit $rc (want 1)"; fi
    # Without the module: the format and the remedy are named, exit 1; the
    # built-in formats still work.
    UVT_OIIO_MODULE=$tmp/no-such-module.so "$UVT" warp tex.ppm "$O/x.png" --affine 1 0 0 0 1 0 >"$tmp/out" 2>"$tmp/err"
    rc=$?
    if [ $rc -eq 1 ] && grep -q "PNG files need OpenImageIO" "$tmp/err" && grep -q "make deps" "$tmp/err" && o_is_empty; then ok; else bad "module missing: exit $rc (want 1), PNG and 'make deps' named"; fi
    UVT_OIIO_MODULE=$tmp/no-such-module.so "$UVT" warp tex.ppm "$N/nomod.ppm" --affine 1 0 0 0 1 0 >"$tmp/out" 2>"$tmp/err"
    if [ $? -eq 0 ] && [ -s "$N/nomod.ppm" ]; then ok; else bad "module missing: PPM still works"; fi
else
    skip "truncated JPEG, NaN EXR, JPEG size limit, missing module: this build has no OpenImageIO"
fi
cd "$ROOT" || exit 1

# ---- outputs (issue 10) ------------------------------------------------------------------------
# Long names: 255 bytes (NAME_MAX) and 237 bytes work for render and warp.
L=$tmp/long
mkdir "$L"
n255=$(awk 'BEGIN { while (n++ < 251) printf "a"; print ".ppm" }')
n237=$(awk 'BEGIN { while (n++ < 233) printf "b"; print ".pfm" }')
for name in "$n255" "$n237"; do
    uvt render $G -o "$L/$name" --quiet
    rc1=$rc
    uvt warp "$L/$name" "$L/w$(echo "$name" | cut -c2-)" --affine 1 0 0 0 1 0
    if [ $rc1 -eq 0 ] && [ $rc -eq 0 ] && [ -s "$L/$name" ] && [ "$(ls -A "$L" | wc -l)" -eq 2 ]; then ok; else bad "a ${#name}-byte output name: render exit $rc1, warp exit $rc, folder: $(ls -A "$L" | wc -l) files"; fi
    rm -f "$L"/*
done
# -o an existing directory, a FIFO, a device: refused before the render,
# and left as they were; nothing else written.
D=$tmp/dst
mkdir "$D" "$D/out.c" "$D/out.ppm.d"
mkfifo "$D/fifo.ppm"
ln -s fifo.ppm "$D/tofifo.ppm"
ln -s missing.ppm "$D/dangling.ppm"
for spec in "out.c:a directory" "fifo.ppm:not a regular file (a FIFO)" "tofifo.ppm:not a regular file (a FIFO)" \
    "dangling.ppm:cannot follow the symbolic link"; do
    f=${spec%%:*} want=${spec#*:}
    before=$(ls -l "$D" | sort)
    timeout 60 "$UVT" render $G -o "$D/$f" --quiet >"$tmp/out" 2>"$tmp/err"
    rc=$?
    if [ $rc -eq 1 ] && grep -q "^uvtrace: $D/$f: .*$want" "$tmp/err" && [ "$(ls -l "$D" | sort)" = "$before" ] &&
        ! grep -q 'tmp-\|probe' "$tmp/err"; then ok; else bad "-o $f: exit $rc (want 1), '$want', folder unchanged"; fi
done
uvt warp "$ROOT/textures/ppm/checker_8x8.ppm" "$D/out.c" --affine 1 0 0 0 1 0
if [ $rc -eq 1 ] && grep -q "^uvtrace: $D/out.c: .*a directory" "$tmp/err"; then ok; else bad "warp -o a directory: exit $rc"; fi
uvt render $G -o /dev/null --quiet
if [ $rc -eq 1 ] && grep -q "^uvtrace: /dev/null: .*not a regular file (a character device)" "$tmp/err" && [ -c /dev/null ]; then ok; else bad "-o /dev/null: exit $rc (want 1), refused"; fi
# A symbolic link is followed: the file it leads to is replaced, the link kept.
echo "old" >"$D/real.ppm"
ln -s real.ppm "$D/link.ppm"
uvt render $G -o "$D/link.ppm" --quiet
if [ $rc -eq 0 ] && [ -L "$D/link.ppm" ] && [ "$(head -c 2 "$D/real.ppm")" = "P6" ]; then ok; else bad "-o a symbolic link: exit $rc, link kept, target replaced"; fi
# An existing read-only file: the same refusal for every format, before the
# render, naming the file; the file is kept. As root (which may write
# anything), the command runs as user 65534.
as_user() {
    if [ "$(id -u)" -ne 0 ]; then "$@"; else setpriv --reuid=65534 --regid=65534 --clear-groups "$@"; fi
}
R=$(mktemp -d)
chmod 777 "$R"
exts="ppm pfm"
[ $oiio -eq 1 ] && exts="$exts png exr jpg"
if [ "$(id -u)" -ne 0 ] || { command -v setpriv >/dev/null 2>&1 && as_user test -r "$G" -a -x "$UVT"; }; then
    for e in $exts; do
        echo "keep me" >"$R/out.$e"
        chmod 444 "$R/out.$e"
        as_user "$UVT" render $G -o "$R/out.$e" --quiet >"$tmp/out" 2>"$tmp/err"
        rc=$?
        if [ $rc -eq 1 ] && grep -q "^uvtrace: $R/out.$e: cannot replace: .*read-only" "$tmp/err" &&
            [ "$(cat "$R/out.$e")" = "keep me" ] && [ "$(ls -A "$R")" = "out.$e" ]; then ok; else bad "read-only out.$e: exit $rc (want 1), kept, named"; fi
        rm -f "$R/out.$e"
    done
else
    skip "read-only outputs: root without setpriv, or files not readable by user 65534"
fi
rm -rf "$R"
# SIGXFSZ under `ulimit -f`: no kill, "File too large", nothing left.
(ulimit -f 8 && exec "$UVT" render $G -o "$O/x.ppm" --size 640x480 --quiet) >"$tmp/out" 2>"$tmp/err"
rc=$?
if [ $rc -eq 1 ] && grep -q "File too large" "$tmp/err" && o_is_empty; then ok; else bad "ulimit -f: exit $rc (want 1), 'File too large', output folder: $(ls -A "$O")"; rm -rf "$O" && mkdir "$O"; fi
(ulimit -f 8 && exec "$UVT" warp "$tmp/in.ppm" "$O/x.ppm" --affine 1 0 0 0 1 0 --size 640x480) >"$tmp/out" 2>"$tmp/err"
rc=$?
if [ $rc -eq 1 ] && grep -q "File too large" "$tmp/err" && o_is_empty; then ok; else bad "warp under ulimit -f: exit $rc (want 1), 'File too large', output folder: $(ls -A "$O")"; rm -rf "$O" && mkdir "$O"; fi

# ---- signals during warp and during the final write (issue 10) ---------------------------------
# caught PID WORD: has the process exec'ed (its command line has WORD) and
# installed its SIGTERM handler (bit 14 of SigCgt, installed last)?
caught() {
    [ -r "/proc/$1/status" ] || return 1
    tr '\000' ' ' <"/proc/$1/cmdline" | grep -q "$2" || return 1
    awk '/^SigCgt:/ { d = substr($2, length($2) - 3, 1); v = index("0123456789abcdef", tolower(d)) - 1
                      exit !(int(v / 4) % 2 == 1) }' "/proc/$1/status"
}
if [ "$slow" = 1 ] || [ ! -r /proc/self/status ]; then
    skip "signals during warp and the final write: under valgrind, or no /proc"
else
    for sig in INT TERM HUP; do
        "$UVT" warp "$tmp/in.ppm" "$O/wbig.ppm" --affine 1 0.3 0 0 1 0 --size 2000x2000 >"$tmp/out" 2>"$tmp/err" &
        pid=$!
        n=0
        while [ $n -lt 200 ] && ! caught $pid wbig; do sleep 0.02; n=$((n + 1)); done
        kill -$sig $pid 2>/dev/null
        wait $pid
        rc=$?
        if [ $rc -eq 1 ] && grep -q "interrupted" "$tmp/err" && ! ls -A "$O" | grep -q 'tmp-'; then ok; else bad "SIG$sig during warp: exit $rc (want 1), 'interrupted', no temporary file ($(ls -A "$O"))"; fi
        rm -rf "$O" && mkdir "$O"
    done
    # Two SIGINTs once the temporary output file is open: the write
    # finishes (signals are blocked during it), then the command stops;
    # no temporary file is left, and OUT is either absent or complete.
    "$UVT" render $G -o "$O/final.ppm" --size 2000x2000 --quiet >"$tmp/out" 2>"$tmp/err" &
    pid=$!
    n=0
    while [ $n -lt 1500 ] && kill -0 $pid 2>/dev/null && ! ls -l /proc/$pid/fd 2>/dev/null | grep -q 'tmp-'; do sleep 0.01; n=$((n + 1)); done
    kill -INT $pid 2>/dev/null
    kill -INT $pid 2>/dev/null
    wait $pid
    rc=$?
    want=$((2000 * 2000 * 3 + 17)) # after "P6\n2000 2000\n255\n"
    got=$(wc -c <"$O/final.ppm" 2>/dev/null || echo 0)
    if [ $rc -ne 0 ] && ! ls -A "$O" | grep -q 'tmp-' && { [ ! -e "$O/final.ppm" ] || [ "$got" -eq $want ]; }; then ok; else bad "two SIGINTs during the final write: exit $rc (want 1), folder: $(ls -A "$O"), $got bytes (want 0 or $want)"; fi
    rm -rf "$O" && mkdir "$O"
fi

# ---- overflow saturates at the output (issue 10) -----------------------------------------------
# ambient 1e30 on a colour of 1e308 (1e38 in a float build) overflows to
# inf: every sphere pixel is FLT_MAX, not black.
big=1e308
[ "$prec" = float ] && big=1e38
printf 'camera eye 0 0 4 look_at 0 0 0 fov 20 size 5 5\nambient 1e30 1e30 1e30\nmaterial m color %s %s %s\nsphere center 0 0 0 radius 1 material m\n' $big $big $big >"$tmp/amb.scene"
uvt render "$tmp/amb.scene" -o "$tmp/amb.pfm" --quiet
if [ $rc -eq 0 ]; then
    res=$(pfm_values "$tmp/amb.pfm" | awk '{ n++; if ($1 + 0 == 3.4028235e+38 || $1 ~ /3\.4028235e\+38/) m++ } END { printf "%d of %d", m, n; exit m != n }') &&
        ok || bad "ambient overflow saturates to FLT_MAX: $res"
else
    bad "ambient overflow render exit $rc"
fi

finish
