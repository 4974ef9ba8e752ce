#!/bin/sh
# run.sh - the layout checks of the source tree (make check-layout). Each
# tests/layout/*.check is a shell fragment run with the repository as the
# current directory and two functions: `ok` counts a check that held, `bad
# "why"` one that did not. Prints "layout: N passed, N failed".
set -u
top=$(cd "$(dirname "$0")/../.." && pwd)
cd "$top" || exit 1
passed=0
failed=0
ok() { passed=$((passed + 1)); }
bad() { failed=$((failed + 1)); echo "layout: FAILED: $1"; }
for f in tests/layout/*.check; do
    [ -f "$f" ] || continue
    . "./$f"
done
echo "layout: $passed passed, $failed failed"
[ $failed -eq 0 ]
