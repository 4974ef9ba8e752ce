#!/bin/sh
# tests/preview/run.sh UVTRACE - tests of `uvtrace preview`, the GLFW window:
# the command line (help, usage errors, no display), then, under Xvfb with
# Mesa's software OpenGL, scripted runs whose window is read back
# (--screenshot, glReadPixels) and compared with `uvtrace render` of the same
# view, after switching filter, wrap mode, AOV and spp, orbiting and
# resetting, saving with S, and cancelling refinements in flight.
#
# Run from anywhere: `tests/preview/run.sh build/double/uvtrace`. Needs POSIX
# sh, awk, od, cmp and, for the window tests, Xvfb (Debian: xvfb) and Mesa
# (libgl1-mesa-dri); without Xvfb those are skipped with a SKIP line, and
# without GLFW in the build everything but the one-line refusal is skipped.
# Closes with exactly "preview: N passed, N failed"; exits non-zero on a
# failure.
#
# TOLERANCE of screenshot vs render: both are 8-bit codes (the preview
# encodes each rendered value with the writer's rounding, the screenshot
# reads the framebuffer bytes back unchanged), so they should be equal; the
# test allows a difference of at most 1 code on at most 0.1 % of the values
# and never more than 2 codes (a driver that dithers or filters by one code),
# and reports the largest difference it saw. "Changes the picture" means at
# least 2 % of the values differ by more than 8 codes.
set -u

suite=preview
stderr_lines=6
. "$(dirname "$0")/../cli/lib.sh"
xvfb_pid=
cleanup() {
    if [ -n "$xvfb_pid" ]; then kill "$xvfb_pid" 2>/dev/null; wait "$xvfb_pid" 2>/dev/null; fi
    rm -rf "$tmp"
}

S=tests/preview/small.scene

# ---- a build without GLFW: one line, exit 1 ----------------------------------------
uvt preview --help
if [ $rc -eq 1 ] && grep -q "without GLFW" "$tmp/err"; then
    if [ "$(wc -l <"$tmp/err")" -eq 1 ] && [ ! -s "$tmp/out" ]; then ok; else bad "no-GLFW build: one line on stderr"; fi
    skip "preview window tests: this uvtrace was built without GLFW/OpenGL"
    finish
fi

# ---- the command line ----------------------------------------------------------------
if [ $rc -eq 0 ] && grep -q "orbit" "$tmp/out" && grep -q "Esc / Q" "$tmp/out" &&
    grep -q "nearest / bilinear" "$tmp/out" && grep -q -- "--screenshot" "$tmp/out" &&
    grep -q -- "--frames" "$tmp/out"; then ok; else bad "preview --help lists mouse, keys and options"; fi

uvt preview
if [ $rc -eq 2 ] && grep -q "missing SCENE" "$tmp/err"; then ok; else bad "preview without SCENE: exit 2 (got $rc)"; fi
uvt preview $S --bogus
if [ $rc -eq 2 ] && grep -q "unknown option" "$tmp/err"; then ok; else bad "unknown option: exit 2 (got $rc)"; fi
uvt preview $S --spp 0
if [ $rc -eq 2 ]; then ok; else bad "--spp 0: exit 2 (got $rc)"; fi
uvt preview $S --keys N,X
if [ $rc -eq 2 ] && grep -q "unknown key 'X'" "$tmp/err"; then ok; else bad "--keys with an unknown key: exit 2 (got $rc)"; fi
uvt preview $S --aov colour
if [ $rc -eq 2 ] && grep -q "barycentric or lod)" "$tmp/err"; then ok; else bad "--aov colour: exit 2, listing every AOV the preview shows (got $rc)"; fi
uvt preview "$tmp/missing.scene"
if [ $rc -eq 1 ] && grep -q "missing.scene" "$tmp/err"; then ok; else bad "a missing scene file: exit 1 naming it (got $rc)"; fi
# No display at all: exit 1, one line that says what to do.
env -u DISPLAY -u WAYLAND_DISPLAY "$UVT" preview $S --frames 1 >"$tmp/out" 2>"$tmp/err"
rc=$?
if [ $rc -eq 1 ] && [ "$(wc -l <"$tmp/err")" -eq 1 ] && grep -q "cannot open a window" "$tmp/err"; then
    ok
else
    bad "no display: exit 1 with one line (got $rc)"
fi

# ---- under Xvfb ------------------------------------------------------------------------
if ! command -v Xvfb >/dev/null 2>&1; then
    skip "preview window tests: Xvfb is not installed (Debian: apt-get install xvfb libgl1-mesa-dri)"
    finish
fi
# Xvfb picks a free display itself and writes its number to fd 3.
Xvfb -displayfd 3 -screen 0 1280x1024x24 -nolisten tcp 3>"$tmp/display" 2>"$tmp/xvfb.log" &
xvfb_pid=$!
n=0
while [ ! -s "$tmp/display" ] && [ $n -lt 100 ]; do sleep 0.1; n=$((n + 1)); done
if [ ! -s "$tmp/display" ]; then
    bad "Xvfb did not start: $(head -c 300 "$tmp/xvfb.log")"
    finish
fi
DISPLAY=:$(head -n 1 "$tmp/display")
export DISPLAY
unset WAYLAND_DISPLAY
LIBGL_ALWAYS_SOFTWARE=1
export LIBGL_ALWAYS_SOFTWARE

# ppm_values FILE: the header line "W H" then one byte value a line.
ppm_values() {
    hdrlen=$(awk 'NR <= 3' "$1" | wc -c)
    awk 'NR == 2 { print $1, $2 }' "$1"
    od -An -v -tu1 -j "$hdrlen" "$1" | awk '{ for (i = 1; i <= NF; i++) print $i }'
}
# same A B: A and B have the same size and agree within the tolerance above;
# prints "max=D over1=N of T" to $tmp/cmp, and keeps the largest difference
# of all comparisons in $tmp/maxdiff.
same() {
    ppm_values "$1" >"$tmp/a.txt" 2>/dev/null
    ppm_values "$2" >"$tmp/b.txt" 2>/dev/null
    paste "$tmp/a.txt" "$tmp/b.txt" | awk '
        NR == 1 { if ($1 != $3 || $2 != $4) { print "sizes " $1 "x" $2 " and " $3 "x" $4; bad = 1 }; next }
        { n++; d = $1 - $2; if (d < 0) d = -d; if (d > max) max = d; if (d > 1) over++; if (NF != 2) bad = 1 }
        END { printf "max=%d over1=%d of %d\n", max, over, n
              exit (bad || n == 0 || max > 2 || over > 0.001 * n) }' >"$tmp/cmp"
    r=$?
    m=$(sed -n 's/.*max=\([0-9]*\).*/\1/p' "$tmp/cmp")
    if [ -n "$m" ] && [ "$m" -gt "$(cat "$tmp/maxdiff")" ]; then echo "$m" >"$tmp/maxdiff"; fi
    return $r
}
echo 0 >"$tmp/maxdiff"
# differs A B: the same size, and at least 2 % of the values differ by more than 8.
differs() {
    ppm_values "$1" >"$tmp/a.txt" 2>/dev/null
    ppm_values "$2" >"$tmp/b.txt" 2>/dev/null
    paste "$tmp/a.txt" "$tmp/b.txt" | awk '
        NR == 1 { if ($1 != $3 || $2 != $4) bad = 1; next }
        { n++; d = $1 - $2; if (d < 0) d = -d; if (d > 8) over++ }
        END { printf "over8=%d of %d\n", over, n; exit (bad || n == 0 || over < 0.02 * n) }' >"$tmp/cmp"
}

# preview NAME ARGS...: a scripted preview of the small scene, screenshot
# $tmp/NAME.ppm, stderr kept in $tmp/NAME.err.
preview() {
    name=$1
    shift
    "$UVT" preview $S --threads 2 --screenshot "$tmp/$name.ppm" -v "$@" >"$tmp/out" 2>"$tmp/err"
    rc=$?
    cp "$tmp/err" "$tmp/$name.err"
}
# render NAME SCENE ARGS...: uvtrace render to $tmp/NAME.ppm.
render() {
    name=$1
    scene=$2
    shift 2
    "$UVT" render "$scene" -o "$tmp/$name.ppm" --quiet "$@" >"$tmp/out" 2>"$tmp/err" || echo "render $name failed" >&2
}

# Variants of the small scene for the filter and wrap checks; the texture
# paths are made absolute so the copies can live in $tmp.
root=$(pwd)
for v in "nearest:filter bilinear:filter nearest" "clamp:wrap repeat:wrap clamp" "mirror:wrap repeat:wrap mirror"; do
    name=${v%%:*}
    rest=${v#*:}
    sed -e "s|$(printf '%s' "${rest%%:*}")|${rest#*:}|" -e "s|\"\.\./\.\./|\"$root/|" $S >"$tmp/$name.scene"
done

# 1. The finished preview is what render writes, and it started small.
render r_color $S --spp 4
preview p_color --spp 4
if [ $rc -eq 0 ] && same "$tmp/p_color.ppm" "$tmp/r_color.ppm"; then ok; else bad "preview --spp 4 = render --spp 4: $(cat "$tmp/cmp")"; fi
first=$(grep "rendered" "$tmp/p_color.err" | head -n 1)
case $first in
*"rendered 40x30, 1 spp, color"*) ok ;;
*) bad "the first frame is 1/4 size at 1 spp: '$first'" ;;
esac
if grep -q "rendered 160x120, 1 spp" "$tmp/p_color.err" && grep -q "160x120, 4 spp.*(done)" "$tmp/p_color.err"; then
    ok
else
    bad "refinement 1/4 size -> 1 spp -> 4 spp (done)"
fi

# 2. Filter: N switches to nearest, exactly a nearest scene's render; B goes back.
render r_nearest "$tmp/nearest.scene" --spp 4
preview p_nearest --spp 4 --keys N
if [ $rc -eq 0 ] && same "$tmp/p_nearest.ppm" "$tmp/r_nearest.ppm"; then ok; else bad "N: preview = render with filter nearest: $(cat "$tmp/cmp")"; fi
if differs "$tmp/p_nearest.ppm" "$tmp/p_color.ppm"; then ok; else bad "N changes the picture: $(cat "$tmp/cmp")"; fi
preview p_back --spp 4 --keys N,B
if [ $rc -eq 0 ] && same "$tmp/p_back.ppm" "$tmp/r_color.ppm"; then ok; else bad "N then B: back to bilinear: $(cat "$tmp/cmp")"; fi

# 2b. F cycles the filters from the scene's bilinear: trilinear, ewa, then
# nearest; each exactly render --filter of the same name (the left quad's
# grid is minified, so the filtered ones differ from bilinear).
render r_trilinear $S --spp 4 --filter trilinear
render r_ewa $S --spp 4 --filter ewa
preview p_trilinear --spp 4 --keys F
if [ $rc -eq 0 ] && same "$tmp/p_trilinear.ppm" "$tmp/r_trilinear.ppm"; then ok; else bad "F: preview = render --filter trilinear: $(cat "$tmp/cmp")"; fi
if differs "$tmp/p_trilinear.ppm" "$tmp/p_color.ppm"; then ok; else bad "F changes the picture: $(cat "$tmp/cmp")"; fi
preview p_ewa --spp 4 --keys F,F
if [ $rc -eq 0 ] && same "$tmp/p_ewa.ppm" "$tmp/r_ewa.ppm"; then ok; else bad "F F: preview = render --filter ewa: $(cat "$tmp/cmp")"; fi
preview p_fnearest --spp 4 --keys F,F,F
if [ $rc -eq 0 ] && same "$tmp/p_fnearest.ppm" "$tmp/r_nearest.ppm"; then ok; else bad "F F F: nearest: $(cat "$tmp/cmp")"; fi

# 3. Wrap: W goes from the scene's repeat to clamp, then to mirror.
render r_clamp "$tmp/clamp.scene" --spp 4
render r_mirror "$tmp/mirror.scene" --spp 4
preview p_clamp --spp 4 --keys W
if [ $rc -eq 0 ] && same "$tmp/p_clamp.ppm" "$tmp/r_clamp.ppm"; then ok; else bad "W: wrap clamp: $(cat "$tmp/cmp")"; fi
if differs "$tmp/p_clamp.ppm" "$tmp/p_color.ppm"; then ok; else bad "W changes the picture: $(cat "$tmp/cmp")"; fi
preview p_mirror --spp 4 --keys W,W
if [ $rc -eq 0 ] && same "$tmp/p_mirror.ppm" "$tmp/r_mirror.ppm"; then ok; else bad "W W: wrap mirror: $(cat "$tmp/cmp")"; fi

# 4. AOVs: a steps forward (uv, normal, depth), A back (lod, barycentric), each
# as render --aov writes it in 8 bits (depth divided by its maximum).
keys=""
for aov in uv normal depth; do
    keys=${keys:+$keys,}a
    render "r_$aov" $S --spp 4 --aov $aov
    preview "p_$aov" --spp 4 --keys $keys
    if [ $rc -eq 0 ] && same "$tmp/p_$aov.ppm" "$tmp/r_$aov.ppm"; then ok; else bad "keys $keys: aov $aov: $(cat "$tmp/cmp")"; fi
done
if differs "$tmp/p_uv.ppm" "$tmp/p_color.ppm"; then ok; else bad "a changes the picture: $(cat "$tmp/cmp")"; fi
# The lod AOV (after barycentric), colour-coded as render writes it, with
# the EWA filter so that the levels are not all 0.
render r_lod $S --spp 4 --aov lod --filter ewa
preview p_lod --spp 4 --keys F,F,a,a,a,a,a
if [ $rc -eq 0 ] && same "$tmp/p_lod.ppm" "$tmp/r_lod.ppm"; then ok; else bad "F F and five a: aov lod: $(cat "$tmp/cmp")"; fi
render r_barycentric $S --spp 4 --aov barycentric
preview p_barycentric --spp 4 --keys A,A
if [ $rc -eq 0 ] && same "$tmp/p_barycentric.ppm" "$tmp/r_barycentric.ppm"; then ok; else bad "A A: aov barycentric: $(cat "$tmp/cmp")"; fi

# 5. spp: '-' halves the target (4 -> 2); the result is render --spp 2.
render r_spp2 $S --spp 2
preview p_spp2 --spp 4 --keys -
if [ $rc -eq 0 ] && same "$tmp/p_spp2.ppm" "$tmp/r_spp2.ppm" && grep -q "160x120, 2 spp.*(done)" "$tmp/p_spp2.err"; then
    ok
else
    bad "-: spp 2 = render --spp 2: $(cat "$tmp/cmp")"
fi

# 6. The camera: orbit and zoom change the picture; R brings back exactly the
# scene's view.
preview p_orbit --spp 4 --keys LEFT,UP
if [ $rc -eq 0 ] && differs "$tmp/p_orbit.ppm" "$tmp/p_color.ppm"; then ok; else bad "LEFT UP orbit the camera: $(cat "$tmp/cmp")"; fi
preview p_reset --spp 4 --keys LEFT,UP,PAGEUP,R
if [ $rc -eq 0 ] && same "$tmp/p_reset.ppm" "$tmp/r_color.ppm"; then ok; else bad "R resets the view: $(cat "$tmp/cmp")"; fi

# 7. S saves through the writer of render: the same file, byte for byte.
preview p_save --spp 4 --keys S,a,S -o "$tmp/saved.ppm"
if [ $rc -eq 0 ] && cmp -s "$tmp/saved.ppm" "$tmp/r_uv.ppm" && [ "$(grep -c "saved" "$tmp/p_save.err")" -eq 2 ]; then
    ok
else
    bad "S saves the image as render writes it (second save: the uv AOV)"
fi

# 8. Keys pressed while a refinement is in flight cancel it; the last view
# still ends exactly as render's (color again after six AOV steps).
render r_spp16 $S --spp 16
preview p_cancel --spp 16 --keys '!a,!a,!a,!a,!a,!a'
if [ $rc -eq 0 ] && same "$tmp/p_cancel.ppm" "$tmp/r_spp16.ppm"; then ok; else bad "six quick AOV switches end on color = render --spp 16: $(cat "$tmp/cmp")"; fi
if grep -q "cancelled the" "$tmp/p_cancel.err"; then ok; else bad "a key press cancels the render in flight"; fi

# 9. --frames 1 stops after the first frame; --size sets the window and
# image size.
preview p_one --spp 16 --frames 1
if [ $rc -eq 0 ] && [ "$(grep -c "preview: frame" "$tmp/p_one.err")" -eq 1 ] &&
    [ "$(awk 'NR == 2' "$tmp/p_one.ppm")" = "160 120" ]; then ok; else bad "--frames 1 (rc $rc)"; fi
render r_size $S --spp 1 --size 200x100
preview p_size --spp 1 --size 200x100
if [ $rc -eq 0 ] && same "$tmp/p_size.ppm" "$tmp/r_size.ppm"; then ok; else bad "--size 200x100: $(cat "$tmp/cmp")"; fi

# 10. A resized window: 400x240 shows the 160x120 image at scale 2 (each
# pixel a 2 x 2 block), centred between two bars 40 pixels wide of the clear
# colour 0.12 (code 31, within 1).
render r_spp1 $S --spp 1
preview p_resize --spp 1 --resize 400x240
ppm_values "$tmp/r_spp1.ppm" >"$tmp/a.txt" 2>/dev/null
ppm_values "$tmp/p_resize.ppm" >"$tmp/b.txt" 2>/dev/null
if [ $rc -eq 0 ] && awk '
    FNR == 1 { if (FILENAME == ARGV[1]) { w = $1; h = $2 } else if ($1 != 400 || $2 != 240) bad = 1; next }
    FILENAME == ARGV[1] { ref[nr++] = $1; next }
    { k = nb++; c = k % 3; x = int(k / 3) % 400; y = int(k / 1200)
      if (x < 40 || x >= 360) { if ($1 < 30 || $1 > 32) bars++ }
      else { d = $1 - ref[((int(y / 2) * w) + int((x - 40) / 2)) * 3 + c]; if (d < 0) d = -d; if (d > max) max = d; if (d > 1) over++ } }
    END { printf "max=%d over1=%d bars_off=%d of %d\n", max, over, bars, nb
          exit (bad || nb != 400 * 240 * 3 || max > 2 || over > 0.001 * nb || bars > 0) }' "$tmp/a.txt" "$tmp/b.txt" >"$tmp/cmp"; then
    ok
else
    bad "--resize 400x240: the image at scale 2, centred: $(cat "$tmp/cmp")"
fi

# 11. A screenshot that cannot be written: exit 1, nothing left behind.
"$UVT" preview $S --spp 1 --screenshot "$tmp/nodir/x.ppm" >"$tmp/out" 2>"$tmp/err"
rc=$?
if [ $rc -eq 1 ] && [ ! -e "$tmp/nodir" ] && grep -q "nodir" "$tmp/err"; then ok; else bad "unwritable --screenshot: exit 1 (got $rc)"; fi

echo "preview: largest difference screenshot vs render: $(cat "$tmp/maxdiff") codes of 255"
finish
