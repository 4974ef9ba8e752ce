#!/bin/sh
# make-check.sh - checks the Makefile itself. Prints "make: N passed, N failed".
#  1. The flags uvtrace requires come after the user's: with
#     CFLAGS='-O2 -ffp-contract=fast -std=gnu89' (and the C++ equivalent),
#     every compile and link line of `make all` and the test programs still
#     ends with -ffp-contract=off and -std=c99 / -std=c++17 as the last word
#     of its kind (gcc and clang obey the last one).
#  2. `make help` names every .PHONY target.
#  3. tests/sum-results.sh reports the skipped checks and why.
#  4. No test uses a fixed name in /tmp instead of $TMPDIR.
set -u
make=${MAKE:-make}
top=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/uvt-makecheck.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT
passed=0
failed=0
ok() { passed=$((passed + 1)); }
bad() { failed=$((failed + 1)); echo "make-check: FAILED: $1"; }
cd "$top" || exit 1
unset MAKEFLAGS MFLAGS MAKELEVEL
for real in double float; do
    # -n -B: print every command without running it, into a scratch BUILD.
    $make --no-print-directory -n -B BUILD="$tmp/b" REAL=$real \
        CFLAGS='-O2 -ffp-contract=fast -std=gnu89' CXXFLAGS='-O2 -ffp-contract=fast -std=gnu++98' \
        all "$tmp/b/$real/tests/test_triangle" > "$tmp/n" 2>&1 || { cat "$tmp/n"; bad "make -n all (REAL=$real)"; continue; }
    grep -E -- ' -ffp-contract=fast ' "$tmp/n" | grep -E -- ' -o ' > "$tmp/lines"
    n=$(wc -l < "$tmp/lines")
    [ "$n" -ge 20 ] && ok || bad "only $n compile lines carry the user's CFLAGS (REAL=$real)"
    wrong=$(awk '{ fp = ""; std = "";
                   for (i = 1; i <= NF; i++) { if ($i ~ /^-ffp-contract=/) fp = $i; if ($i ~ /^-std=/) std = $i }
                   if (fp != "-ffp-contract=off" || (std != "-std=c99" && std != "-std=c++17")) print fp, std, $NF }' "$tmp/lines" | head -n 3)
    [ -z "$wrong" ] && ok || bad "the user's CFLAGS win over the required ones (REAL=$real; last flag, output): $wrong"
done

phony=$(sed -e ':a' -e '/\\$/N; s/\\\n//; ta' Makefile | sed -n 's/^\.PHONY:\(.*\)/\1/p' | tr ' \t' '\n\n' | grep . | sort -u)
$make --no-print-directory -s help > "$tmp/help" 2>&1
missing=
for t in $phony; do
    grep -Eq "^make $t( |$)" "$tmp/help" || missing="$missing $t"
done
[ -n "$phony" ] && [ -z "$missing" ] && ok || bad "make help does not list:$missing"

# The total line counts the SKIP lines of the parts and names each reason.
printf 'a: 3 passed, 0 failed\n      SKIP x: needs y\nSKIP z (make deps)\n  SKIP x: needs y\nb: 2 passed, 0 failed\n' > "$tmp/results"
tests/sum-results.sh "$tmp/results" > "$tmp/total"
printf 'total: 5 passed, 0 failed, 2 skipped:\n  SKIP x: needs y\n  SKIP z (make deps)\n' | cmp -s - "$tmp/total" && ok || bad "sum-results.sh: $(cat "$tmp/total")"

# Temporary files go under $TMPDIR: no fixed name in /tmp in the tests.
fixed=$(grep -rn '/tmp/' tests | grep -v 'TMPDIR:-/tmp}' | grep -v '^tests/make-check.sh:' | head -n 3)
[ -z "$fixed" ] && ok || bad "fixed names in /tmp: $fixed"

echo "make: $passed passed, $failed failed"
[ $failed -eq 0 ]
