#!/bin/sh
# tests/cli/explain.sh UVTRACE - `uvtrace explain`: its numbers are the
# renderer's. For pixels of every example scene (at a quarter of the size),
# the (u, v), barycentrics and colour in `explain --json` must be bit for bit
# the floats `uvtrace render --aov uv|barycentric|color --spp 1` writes into
# PFM files for those pixels; the JSON must parse and carry the documented
# keys; the text names every step; a miss says so; bad pixels and samples
# are usage errors. Needs python3 (to read JSON and PFM); closes with
# "explain: N passed, N failed".
set -u

suite=explain
. "$(dirname "$0")/lib.sh"
if ! command -v python3 >/dev/null 2>&1; then
    skip "explain tests: python3 is not installed"
    finish
fi

# compare.py JSON PFM_UV PFM_BARY PFM_COLOR: prints what differs, exits 1 if anything does.
cat > "$tmp/compare.py" <<'PY'
import json, struct, sys

def pfm(path):
    with open(path, 'rb') as f:
        data = f.read()
    parts = data.split(b'\n', 3)
    assert parts[0] == b'PF', path
    w, h = map(int, parts[1].split())
    assert float(parts[2]) < 0
    raw = parts[3]
    vals = struct.unpack('<%df' % (w * h * 3), raw[:w * h * 12])
    return w, h, vals

def at(img, x, y):
    w, h, vals = img
    row = h - 1 - y  # PFM rows go bottom to top
    i = (row * w + x) * 3
    return vals[i:i + 3]

def f32(v):
    return struct.unpack('<f', struct.pack('<f', v))[0]

e = json.load(open(sys.argv[1]))
problems = []
for key in ('ray', 'hit', 'uv', 'texel', 'shading', 'color', 'aov', 'pixel', 'sample', 'spp'):
    if key not in e:
        problems.append('missing key ' + key)
x, y = e['pixel']
for name, path, got in (('uv', sys.argv[2], e['aov']['uv']),
                        ('barycentric', sys.argv[3], e['aov']['barycentric']),
                        ('color', sys.argv[4], e['color']['pixel']),
                        ('color (sample)', sys.argv[4], e['aov']['color'])):
    want = at(pfm(path), x, y)
    if [f32(v) for v in got] != list(want):
        problems.append('%s at (%d, %d): explain %r, render %r' % (name, x, y, got, want))
if e['hit'] is not None:
    if e['hit']['kind'] == 'triangle' and [f32(v) for v in e['hit']['coords']] != list(at(pfm(sys.argv[3]), x, y)):
        problems.append('triangle coords differ from the barycentric AOV')
    u, v = e['uv']['u'], e['uv']['v']
    if e['texel'] is not None and e['texel']['filter'] in ('nearest', 'bilinear') and not e['texel']['matches']:
        problems.append('texture lookup does not match')
    if not all(k in e['hit'] for k in ('kind', 't', 'point', 'primitive')):
        problems.append('hit keys')
print('\n'.join(problems))
sys.exit(1 if problems else 0)
PY

# ---- every example scene: explain == render ---------------------------------
# A build without OpenImageIO cannot read the PNG textures of some example
# scenes: those scenes (and the checks that need them) are skipped, and say so
# ($oiio, tests/cli/lib.sh).
skipped=0
hits=0
misses=0
for scene in examples/scenes/*.scene tests/cli/golden/golden.scene; do
    size=$(sed -n 's/^camera .* size \([0-9]*\) \([0-9]*\).*/\1 \2/p' "$scene")
    set -- $size
    w=$(($1 / 4)) h=$(($2 / 4))
    base=$tmp/$(basename "$scene" .scene)
    for aov in uv barycentric color; do
        if ! "$UVT" render "$scene" -o "$base.$aov.pfm" --aov $aov --size "${w}x$h" --quiet 2>"$tmp/err"; then
            if [ $oiio = 0 ] && grep -q "need OpenImageIO" "$tmp/err"; then
                skip "$scene: its textures need OpenImageIO"
                skipped=1
            else
                bad "$scene: render --aov $aov"
            fi
            continue 2
        fi
    done
    for f in "50 50" "30 60" "70 40" "75 75" "10 10"; do
        set -- $f
        px=$((w * $1 / 100)) py=$((h * $2 / 100))
        uvt explain "$scene" --pixel $px $py --size "${w}x$h" --json
        cp "$tmp/out" "$tmp/e.json"
        if [ $rc -eq 0 ] && python3 "$tmp/compare.py" "$tmp/e.json" "$base.uv.pfm" "$base.barycentric.pfm" "$base.color.pfm" >"$tmp/cmp" 2>&1; then
            ok
        else
            bad "$scene pixel ($px, $py): explain --json vs render (exit $rc): $(head -n 3 "$tmp/cmp")"
        fi
        if grep -q '"hit": null' "$tmp/e.json"; then misses=$((misses + 1)); else hits=$((hits + 1)); fi
    done
done
if [ $skipped = 1 ]; then
    skip "hits and misses over every scene: some scenes need OpenImageIO"
elif [ $hits -ge 15 ] && [ $misses -ge 2 ]; then ok; else bad "the pixels should hit ($hits) and miss ($misses)"; fi

# ---- supersampled: sample K of --spp N ------------------------------------------
G=tests/cli/golden/golden.scene
"$UVT" render $G -o "$tmp/g4.pfm" --spp 4 --quiet
uvt explain $G --pixel 20 30 --sample 3 --spp 4 --json
if [ $rc -eq 0 ] && python3 -c '
import json, sys
e = json.load(open(sys.argv[1]))
px, py = e["ray"]["position"]
# sample 3 of 4: stratum (1, 1) of the 2 x 2 grid, jittered inside it
assert e["sample"] == 3 and e["spp"] == 4, e
assert 20.5 <= px < 21 and 30.5 <= py < 31, (px, py)
' "$tmp/out"; then ok; else bad "--sample 3 --spp 4: the sample lies in stratum (1, 1)"; fi
# the pixel colour reported is the 4-sample pixel render writes
cp "$tmp/out" "$tmp/e4.json"
if python3 -c '
import json, struct, sys
e = json.load(open(sys.argv[1]))
data = open(sys.argv[2], "rb").read().split(b"\n", 3)
w, h = map(int, data[1].split())
x, y = e["pixel"]
i = ((h - 1 - y) * w + x) * 3
want = struct.unpack("<3f", data[3][i * 4:i * 4 + 12])
got = [struct.unpack("<f", struct.pack("<f", v))[0] for v in e["color"]["pixel"]]
assert got == list(want), (got, want)
' "$tmp/e4.json" "$tmp/g4.pfm"; then ok; else bad "--spp 4: color.pixel is the 4-sample pixel"; fi

# ---- text ------------------------------------------------------------------------
# text_has WHAT S...: after `uvt explain`, exit 0 and every S in its output.
text_has() {
    what=$1
    shift
    missing=
    for s in "$@"; do
        grep -qF "$s" "$tmp/out" || missing="$missing '$s'"
    done
    if [ $rc -eq 0 ] && [ -z "$missing" ]; then ok; else bad "$what (exit $rc), missing:$missing"; fi
}
if [ $oiio = 1 ]; then
uvt explain examples/scenes/sphere_map.scene --pixel 320 240
text_has "text for a sphere pixel" "1. the camera ray" "dir = normalize(w + a r + b s)" "2. the hit" \
    "sphere 0" "theta = atan2" "u = (theta + pi) / 2 pi" "v = phi / pi" "x = u W" "y = v H" "bilinear:" \
    "weight" "blend to exactly" "albedo" "light 0" "n . l" "8-bit sRGB"
uvt explain examples/scenes/triangle_uv.scene --pixel 200 180
text_has "text for a triangle pixel" "triangle: mesh 0, face 0" "(s, t, w) =" "(u0, v0) =" \
    "u = s u0 + t u1 + w u2 =" "v = s v0 + t v1 + w v2 ="
uvt explain examples/scenes/wrap_modes.scene --pixel 600 220
text_has "text for a quad pixel" "quad: mesh" "(alpha, beta) =" "(u3, v3) =" "weights (1-alpha)(1-beta)" \
    "less whole wrap periods"
else
    skip "text for sphere, triangle and quad pixels: their scenes' textures need OpenImageIO"
fi
uvt explain $G --pixel 0 0
# (0.3, 0.4, 0.6) as the build holds it: %.9g of the float 0.3 is 0.300000012.
if [ $rc -eq 0 ] && grep -qE "the ray hits nothing: the pixel gets the background \(0\.3(00000012)?, 0\.4(00000006)?, 0\.6(00000024)?\)" "$tmp/out"; then ok; else bad "a miss says so and prints the background"; fi

# ---- usage errors ----------------------------------------------------------------
expect_usage() {
    name=$1 pattern=$2
    shift 2
    uvt explain "$@"
    if [ $rc -eq 2 ] && grep -q -- "$pattern" "$tmp/err" && [ ! -s "$tmp/out" ]; then ok; else
        bad "usage '$name': exit $rc (want 2), want /$pattern/"
    fi
}
expect_usage "no --pixel" "missing --pixel X Y" $G
expect_usage "no scene" "missing SCENE" --pixel 1 1
expect_usage "pixel outside" "is outside the 64x48 image" $G --pixel 64 0
expect_usage "pixel outside --size" "is outside the 10x10 image" $G --pixel 5 10 --size 10x10
expect_usage "negative pixel" "out of range" $G --pixel -1 0
expect_usage "--sample without --spp" "a render with --spp 1 has samples 0..0" $G --pixel 1 1 --sample 1
expect_usage "--sample 4 of 4" "has samples 0..3" $G --pixel 1 1 --sample 4 --spp 4
expect_usage "--pixel needs 2" "needs 2 values" $G --pixel 1
uvt explain $G.missing --pixel 1 1
if [ $rc -eq 1 ] && grep -q "golden.scene.missing" "$tmp/err"; then ok; else bad "a missing scene: exit 1 (got $rc)"; fi
uvt explain --help
if [ $rc -eq 0 ] && grep -q -- "--pixel X Y" "$tmp/out" && grep -q -- "--json" "$tmp/out" && grep -q -- "--sample K" "$tmp/out"; then ok; else bad "explain --help"; fi

finish
