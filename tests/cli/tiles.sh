#!/bin/sh
# tests/cli/tiles.sh UVTRACE - renders split into pieces (`uvtrace render
# --tile K/N`, `--region`), put back together by `uvtrace assemble`, and the
# GNU parallel recipe of examples/distributed/: the assembled image must be
# byte for byte the single render, for every AOV, in float (PFM, EXR) and
# 8-bit files; every way a set of pieces can be wrong is refused with exit
# 1, a message, and no OUT. Called by `make test-cli` after run.sh; closes
# with "tiles: N passed, N failed".
set -u

suite=tiles
. "$(dirname "$0")/lib.sh"

# The golden scene (every kind of primitive and lookup) at 61 x 150: five
# bands of 32 rows (the last one 22 rows), an odd width, 3 samples a pixel
# (a 2 x 2 grid with a hole: the strata are not square).
G=$ROOT/tests/cli/golden/golden.scene
OPTS="--size 61x150 --spp 3 --threads 2 --quiet"

# pieces_match NAME EXT AOV N [PIECE_EXT]: renders the N pieces to
# PIECE_EXT (default EXT), assembles them to EXT, and compares with the
# single render to EXT.
pieces_match() {
    name=$1 ext=$2 aov=$3 n=$4 pext=${5:-$2}
    d=$tmp/$name
    mkdir -p "$d"
    "$UVT" render "$G" -o "$d/full.$ext" --aov "$aov" $OPTS 2>"$tmp/err" || { bad "$name: single render"; return; }
    k=1
    list=
    while [ $k -le "$n" ]; do
        "$UVT" render "$G" -o "$d/p$k.$pext" --aov "$aov" --tile "$k/$n" $OPTS 2>"$tmp/err" ||
            { bad "$name: piece $k/$n"; return; }
        list="$list $d/p$k.$pext"
        k=$((k + 1))
    done
    # shellcheck disable=SC2086
    uvt assemble -o "$d/asm.$ext" $list
    if [ $rc -eq 0 ] && same "$d/asm.$ext" "$d/full.$ext"; then ok; else bad "$name: assembled != single render (exit $rc)"; fi
}

# same A B: the same bytes; for EXR (whose header OpenImageIO stamps with
# the time of writing) the same floats, read through an identity warp into
# PFM (nearest filtering reads each texel as it is).
same() {
    case $1 in
    *.exr)
        "$UVT" warp "$1" "$1.pfm" --affine 1 0 0 0 1 0 --filter nearest 2>/dev/null &&
            "$UVT" warp "$2" "$2.pfm" --affine 1 0 0 0 1 0 --filter nearest 2>/dev/null &&
            cmp -s "$1.pfm" "$2.pfm" ;;
    *) cmp -s "$1" "$2" ;;
    esac
}

# ---- bit for bit, every AOV, float and 8-bit ----------------------------
pieces_match "pfm-color" pfm color 5
for aov in uv normal depth barycentric lod; do
    pieces_match "pfm-$aov" pfm $aov 3
done
pieces_match "ppm-color" ppm color 3
for aov in uv normal barycentric; do
    pieces_match "ppm-$aov" ppm $aov 2
done
# depth in 8 bits is scaled by the whole image's largest depth: the pieces
# are float, the assembled file 8-bit.
pieces_match "ppm-depth-from-pfm" ppm depth 4 pfm
# and the lod AOV in 8 bits is colour-coded, from float pieces as well
pieces_match "ppm-lod-from-pfm" ppm lod 2 pfm
# the colour of 8-bit pieces, assembled to a float file, is the colour of
# the 8-bit codes: not compared; 8-bit pieces into 8-bit OUT are above.
pieces_match "pfm-one-piece" pfm color 1
if [ $oiio -eq 1 ]; then
    pieces_match "exr-color" exr color 3
    pieces_match "exr-uv" exr uv 2
    pieces_match "png-color" png color 3
    pieces_match "png-from-exr" png color 3 exr
else
    skip "EXR and PNG pieces: this build has no OpenImageIO"
fi

# The sidecar says where piece 2 of 5 goes: 150 rows are 5 bands of 32.
if grep -qx 'region 0 32 61 64' "$tmp/pfm-color/p2.pfm.piece" &&
    grep -qx 'tile 2 5' "$tmp/pfm-color/p2.pfm.piece" &&
    grep -qx 'full 61 150' "$tmp/pfm-color/p2.pfm.piece" &&
    grep -qx 'region 0 128 61 150' "$tmp/pfm-color/p5.pfm.piece"; then ok; else bad "sidecar regions"; fi
# A 600-row image in 4 pieces: tile rows 0-3, 4-8, 9-13, 14-18 (piece.h).
uvt render "$G" -o "$tmp/band.pfm" --size 8x600 --tile 2/4 --quiet
if [ $rc -eq 0 ] && grep -qx 'region 0 128 8 288' "$tmp/band.pfm.piece"; then ok; else bad "600 rows, piece 2/4 = rows 128..287"; fi

# ---- --region: a 2 x 2 grid of windows assembles too ----------------------
d=$tmp/region
mkdir -p "$d"
"$UVT" render "$G" -o "$d/full.pfm" --aov barycentric $OPTS
"$UVT" render "$G" -o "$d/a.pfm" --aov barycentric --region 0 0 20 70 $OPTS &&
    "$UVT" render "$G" -o "$d/b.pfm" --aov barycentric --region 20 0 61 70 $OPTS &&
    "$UVT" render "$G" -o "$d/c.pfm" --aov barycentric --region 0 70 33 150 $OPTS &&
    "$UVT" render "$G" -o "$d/d.pfm" --aov barycentric --region 33 70 61 150 $OPTS
uvt assemble -o "$d/asm.pfm" "$d/a.pfm" "$d/b.pfm.piece" "$d/c.pfm" "$d/d.pfm"
if [ $rc -eq 0 ] && cmp -s "$d/asm.pfm" "$d/full.pfm"; then ok; else bad "--region grid assembled (exit $rc)"; fi
if [ "$(head -c 11 "$d/b.pfm")" = "$(printf 'PF\n41 70\n-1')" ]; then ok; else bad "--region 20 0 61 70 is a 41 x 70 image"; fi

# ---- refusals: exit 1, a message, no OUT ------------------------------------
P=$tmp/pfm-color
# expect_refusal NAME PATTERN ARGS...
expect_refusal() {
    name=$1 pattern=$2
    shift 2
    rm -f "$tmp/no.pfm"
    uvt assemble -o "$tmp/no.pfm" "$@"
    if [ $rc -eq 1 ] && grep -q -- "$pattern" "$tmp/err" && [ ! -e "$tmp/no.pfm" ]; then ok; else
        bad "refusal '$name': exit $rc (want 1), want /$pattern/ in: $(head -n 1 "$tmp/err")"
    fi
}
expect_refusal "missing piece" "missing piece 3 of 5 (rows 64..95)" "$P/p1.pfm" "$P/p2.pfm" "$P/p4.pfm" "$P/p5.pfm"
expect_refusal "missing pieces" "missing pieces 1, 5 of 5" "$P/p2.pfm" "$P/p3.pfm" "$P/p4.pfm"
expect_refusal "the same piece twice" "overlap in columns 0..60, rows 32..63 (the same piece twice?)" \
    "$P/p1.pfm" "$P/p2.pfm" "$P/p2.pfm" "$P/p3.pfm" "$P/p4.pfm" "$P/p5.pfm"
"$UVT" render "$G" -o "$tmp/spp1.pfm" --tile 2/5 --size 61x150 --quiet
expect_refusal "another spp" "not from the same render as .*: spp 1, not 3" "$P/p1.pfm" "$tmp/spp1.pfm"
expect_refusal "another aov" "aov uv, not color" "$P/p1.pfm" "$tmp/pfm-uv/p2.pfm"
"$UVT" render "$G" -o "$tmp/nearest.pfm" --tile 2/5 --filter nearest $OPTS
expect_refusal "another --filter" "--filter nearest, not (the scene's)" "$P/p1.pfm" "$tmp/nearest.pfm"
expect_refusal "another N" "one of 3 pieces, not of 5" "$P/p1.pfm" "$tmp/ppm-color/p2.ppm"
sed 's/^scene .*/scene 0123456789abcdef/' "$P/p2.pfm.piece" > "$tmp/other.pfm.piece"
cp "$P/p2.pfm" "$tmp/other.pfm"
expect_refusal "another scene" "another scene file" "$P/p1.pfm" "$tmp/other.pfm"
sed 's/^full .*/full 61 151/' "$P/p2.pfm.piece" > "$tmp/other.pfm.piece"
expect_refusal "another size" "image size 61x151, not 61x150" "$P/p1.pfm" "$tmp/other.pfm"
cp "$P/p1.pfm.piece" "$tmp/other.pfm.piece"
expect_refusal "image replaced" "is not the one .* describes" "$tmp/other.pfm" "$P/p2.pfm" "$P/p3.pfm" "$P/p4.pfm" "$P/p5.pfm"
cp "$P/p1.pfm" "$tmp/nosidecar.pfm"
expect_refusal "no sidecar" "nosidecar.pfm.piece: no such file" "$tmp/nosidecar.pfm"
printf 'uvtrace-piece 1\nfull 61 150\nregion 0 0 61\n' > "$tmp/other.pfm.piece"
expect_refusal "malformed sidecar" "other.pfm.piece:3: bad value '0 0 61' for 'region'" "$tmp/other.pfm"
printf 'uvtrace-piece 1\nfull 61 150\n' > "$tmp/other.pfm.piece"
expect_refusal "truncated sidecar" "other.pfm.piece:3: file ends early" "$tmp/other.pfm"
printf 'P6\n1 1\n255\nabc' > "$tmp/other.pfm.piece"
expect_refusal "not a sidecar" "other.pfm.piece:1: expected 'uvtrace-piece ...' (not a uvtrace piece sidecar)" "$tmp/other.pfm"
# A window outside the pieces' size: the sidecar is checked on its own.
sed 's/^region .*/region 0 140 61 160/' "$P/p5.pfm.piece" > "$tmp/other.pfm.piece"
expect_refusal "region outside" "other.pfm.piece:3: bad value" "$tmp/other.pfm"
# Windows with a hole: the first pixel no piece covers.
expect_refusal "region gap" "pixel (20, 0) of the 61x150 image is in no piece" "$d/a.pfm" "$d/c.pfm" "$d/d.pfm"

# ---- usage errors: exit 2 ----------------------------------------------------
expect_usage() {
    name=$1 pattern=$2
    shift 2
    uvt render "$G" -o "$tmp/u.pfm" --quiet "$@"
    if [ $rc -eq 2 ] && grep -q -- "$pattern" "$tmp/err" && [ ! -e "$tmp/u.pfm" ] && [ ! -e "$tmp/u.pfm.piece" ]; then ok; else
        bad "usage '$name': exit $rc (want 2), want /$pattern/"
    fi
}
expect_usage "--tile 0/4" "out of range (1 to 4)" --tile 0/4
expect_usage "--tile 5/4" "out of range (1 to 4)" --tile 5/4
expect_usage "--tile 3" "expected K/N" --tile 3
expect_usage "--tile /4" "expected K/N" --tile /4
expect_usage "--tile 1/x" "expected an integer" --tile 1/x
expect_usage "--tile beyond the bands" "only 2 bands of 32 rows; N can be at most 2" --tile 1/3
expect_usage "--tile and --region" "not both" --tile 1/2 --region 0 0 4 4
expect_usage "empty --region" "is empty" --region 5 0 5 4
expect_usage "--region outside" "is not inside the 64x48 image" --region 0 0 65 4
expect_usage "--region needs 4" "needs 4 values" --region 0 0 4
expect_usage "--tile depth to 8 bits" "needs a float OUT" --tile 1/2 --aov depth -o "$tmp/u.ppm"
uvt assemble
if [ $rc -eq 2 ] && grep -q "missing -o OUT" "$tmp/err"; then ok; else bad "assemble without -o"; fi
uvt assemble -o "$tmp/u.pfm"
if [ $rc -eq 2 ] && grep -q "no PIECE given" "$tmp/err"; then ok; else bad "assemble without pieces"; fi
uvt assemble --help
if [ $rc -eq 0 ] && grep -q -- "--output" "$tmp/out" && grep -q "PIECE.piece" "$tmp/out"; then ok; else bad "assemble --help"; fi
uvt render --help
if grep -q -- "--tile K/N" "$tmp/out" && grep -q -- "--region X0 Y0 X1 Y1" "$tmp/out"; then ok; else bad "render --help lists --tile and --region"; fi

# ---- progress: a piece says which it is ----------------------------------
# On a terminal (script(1) gives one) the bar is labelled with the piece;
# without a terminal there is no bar, and the summary still names it.
if command -v script >/dev/null 2>&1; then
    script -qec "'$UVT' render '$G' -o '$tmp/tty.pfm' --tile 2/2 --size 200x64 --threads 1" "$tmp/tty.log" >/dev/null 2>&1
    if grep -q "piece 2/2 *[0-9]*%" "$tmp/tty.log"; then ok; else bad "progress bar labelled 'piece 2/2' on a terminal"; fi
else
    skip "progress on a terminal: no script(1)"
fi
uvt render "$G" -o "$tmp/notty.pfm" --tile 2/2
if [ $rc -eq 0 ] && ! grep -q "%" "$tmp/err" && grep -q "piece 2/2: columns 0..63, rows 32..47 of 64x48" "$tmp/err"; then ok; else bad "no bar without a terminal; summary names the piece"; fi

# ---- examples/distributed ----------------------------------------------------
if command -v parallel >/dev/null 2>&1; then
    d=$tmp/parallel
    mkdir -p "$d"
    "$UVT" render "$G" -o "$d/full.pfm" --aov uv $OPTS
    UVTRACE=$UVT examples/distributed/render-parallel.sh -j 3 -n 5 "$G" "$d/out.pfm" --aov uv $OPTS >"$tmp/out" 2>"$tmp/err"
    rc=$?
    if [ $rc -eq 0 ] && cmp -s "$d/out.pfm" "$d/full.pfm" && [ ! -e "$d/out.pfm.pieces" ]; then ok; else bad "render-parallel.sh -j 3 -n 5 (exit $rc)"; fi
    # A space in the output's name, 8-bit, and the pieces kept.
    "$UVT" render "$G" -o "$d/full.ppm" $OPTS
    UVTRACE=$UVT examples/distributed/render-parallel.sh -j 2 -n 4 -k "$G" "$d/my out.ppm" $OPTS >"$tmp/out" 2>"$tmp/err"
    rc=$?
    if [ $rc -eq 0 ] && cmp -s "$d/my out.ppm" "$d/full.ppm" && [ -s "$d/my out.ppm.pieces/piece-4.ppm.piece" ] ||
        { [ $rc -eq 0 ] && cmp -s "$d/my out.ppm" "$d/full.ppm" && [ -s "$d/my out.ppm.pieces/piece-4.pfm.piece" ]; }; then ok; else bad "render-parallel.sh, a space in OUT, -k (exit $rc)"; fi
    # A failing piece fails the whole run, and no OUT is written.
    UVTRACE=$UVT examples/distributed/render-parallel.sh -j 2 -n 9 "$G" "$d/fail.pfm" $OPTS >"$tmp/out" 2>"$tmp/err"
    rc=$?
    if [ $rc -ne 0 ] && [ ! -e "$d/fail.pfm" ]; then ok; else bad "render-parallel.sh with too many pieces must fail (exit $rc)"; fi
else
    skip "GNU parallel recipe: parallel is not installed (make deps)"
fi
for f in examples/distributed/render-parallel.sh examples/distributed/slurm-piece.sbatch examples/distributed/slurm-submit.sh; do
    if bash -n "$f"; then ok; else bad "bash -n $f"; fi
done
if command -v shellcheck >/dev/null 2>&1; then
    if shellcheck examples/distributed/*.sh examples/distributed/*.sbatch >"$tmp/err" 2>&1; then ok; else bad "shellcheck examples/distributed"; fi
else
    skip "shellcheck examples/distributed: shellcheck is not installed"
fi

finish
