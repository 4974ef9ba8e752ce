# tests/cli/lib.sh - the preamble the command's test scripts share
# (tests/cli/run.sh, tiles.sh, explain.sh and tests/preview/run.sh), sourced
# right after `set -u` with the script's own arguments still in "$@":
#
#     suite=tiles                      # the name of the closing line
#     . "$(dirname "$0")/../cli/lib.sh"
#
# It checks the one argument (the uvtrace to test; a usage line and exit 2
# otherwise) and sets UVT to its absolute path, moves to the repository's
# top folder (ROOT), makes the scratch folder $tmp (removed on exit by
# `cleanup`, which a script may redefine to stop more, and on SIGINT or
# SIGTERM), and defines
#   ok, bad "why"   count a check that held, or one that did not: "FAIL: why"
#                   and the first $stderr_lines (default 4) lines of $tmp/err
#   skip "what"     a "SKIP what" line
#   uvt ARGS...     runs uvtrace, stdout to $tmp/out, stderr to $tmp/err,
#                   exit status in $rc
#   finish          the closing line "SUITE: N passed, N failed", then exit
#                   with status 0 only when nothing failed
#   oiio            1 when this uvtrace was built with OpenImageIO, else 0
if [ $# -ne 1 ] || [ ! -x "$1" ]; then
    echo "usage: $0 PATH/TO/uvtrace" >&2
    exit 2
fi
case $1 in
/*) UVT=$1 ;;
*) UVT=$(pwd)/$1 ;;
esac
# Every script using this file is two folders below the top.
cd "$(dirname "$0")/../.." || exit 1
ROOT=$(pwd)

tmp=$(mktemp -d) || exit 1
cleanup() { rm -rf "$tmp"; }
trap cleanup EXIT
trap 'exit 1' INT TERM

passed=0
failed=0
: "${stderr_lines:=4}"
ok() { passed=$((passed + 1)); }
bad() {
    failed=$((failed + 1))
    echo "FAIL: $1"
    if [ -s "$tmp/err" ]; then sed -n "1,${stderr_lines}s/^/    stderr: /p" "$tmp/err"; fi
}
skip() { echo "SKIP $1"; }
finish() {
    echo "$suite: $passed passed, $failed failed"
    [ $failed -eq 0 ]
    exit
}

uvt() {
    "$UVT" "$@" >"$tmp/out" 2>"$tmp/err"
    rc=$?
}

if "$UVT" --version | grep -q OpenImageIO; then oiio=1; else oiio=0; fi
