#!/bin/sh
# run-tests.sh - runs test programs, shows each one's closing line, and ends
# with the sum: "N passed, N failed". Exits non-zero if any program fails.
# Usage: run-tests.sh LABEL PROGRAM...
label=$1
shift
passed=0
failed=0
status=0
for prog in "$@"; do
    f=0
    out=$("$prog" 2>&1)
    rc=$?
    last=$(printf '%s\n' "$out" | grep -E '^[0-9]+ passed, [0-9]+ failed' | tail -n 1)
    if [ $rc -ne 0 ] || [ -z "$last" ]; then
        printf '%s\n' "$out"
        status=1
    fi
    if [ -n "$last" ]; then
        p=$(printf '%s' "$last" | sed 's/^\([0-9]*\) passed.*/\1/')
        f=$(printf '%s' "$last" | sed 's/.* \([0-9]*\) failed.*/\1/')
        skipped=$(printf '%s\n' "$out" | grep -E '^SKIP' | awk '!seen[$0]++')
        passed=$((passed + p))
        failed=$((failed + f))
        printf '  %-32s %s\n' "$(basename "$prog")" "$last"
        [ -n "$skipped" ] && printf '%s\n' "$skipped" | sed 's/^/      /'
    else
        printf '  %-32s exited %d without a closing line\n' "$(basename "$prog")" "$rc"
        failed=$((failed + 1))
    fi
    [ $rc -ne 0 ] && [ "$f" = 0 ] && failed=$((failed + 1))
done
printf '%s: %d passed, %d failed\n' "$label" "$passed" "$failed"
exit $status
