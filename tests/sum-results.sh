#!/bin/sh
# sum-results.sh FILE - adds up the "LABEL: N passed, N failed" lines that the
# parts of `make test` appended to FILE and prints the grand total, with the
# number of checks skipped and why: every "SKIP reason" line the parts
# printed (each names what did not run and what it needs), once each.
file=$1
awk -F': ' '/: [0-9]+ passed, [0-9]+ failed/ {
    split($NF, a, " "); p += a[1]; f += a[3]
}
/^[ \t]*SKIP/ {
    line = $0
    sub(/^[ \t]*/, "", line)
    if (!(line in seen)) { seen[line] = 1; reasons[++s] = line }
}
END {
    if (s > 0) {
        printf "total: %d passed, %d failed, %d skipped:\n", p, f, s
        for (i = 1; i <= s; i++) printf "  %s\n", reasons[i]
    } else
        printf "total: %d passed, %d failed, 0 skipped\n", p, f
    exit f > 0
}' "$file"
