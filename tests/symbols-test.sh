#!/bin/sh
# symbols-test.sh INCLUDEDIR LIBUVTRACE.so [MODULE.so] [CPPFLAGS...] - checks
# what a shared library exports (nm -D --defined-only): no internal uvt__
# symbol, every function the public headers declare, and nothing else; the
# OpenImageIO module, when given, exports its entry point uvt__oiio_module_v1
# only. The declared names come from the headers themselves, run through
# the preprocessor (so #if branches count as the library saw them).
# Prints "symbols: N passed, N failed".
set -u
inc=$1 lib=$2 mod=${3:-}
[ $# -ge 3 ] && shift 3 || shift $#
passed=0
failed=0
ok() { passed=$((passed + 1)); }
bad() { failed=$((failed + 1)); echo "symbols-test: FAILED: $1"; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/uvt-symbols.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT
if ! command -v nm >/dev/null 2>&1 || ! command -v python3 >/dev/null 2>&1; then
    echo "SKIP the exported-symbols check: nm or python3 is not installed (make deps)"
    echo "symbols: 0 passed, 0 failed"
    exit 0
fi
# Function declarations at file scope: statements that end in ';' outside
# any braces, are not typedefs, and whose declarator is NAME(...).
${CC:-cc} -E -P -std=c99 -I"$inc" "$@" "$inc/uvtrace.h" > "$tmp/pp.c" || { bad "preprocess uvtrace.h"; exit 1; }
python3 - "$tmp/pp.c" > "$tmp/declared" <<'EOP'
import re, sys
text = open(sys.argv[1]).read()
depth, stmt, names = 0, "", set()
for ch in text:
    stmt += ch
    if ch == "{":
        depth += 1
    elif ch == "}":
        depth -= 1
        if depth == 0 and not re.match(r"\s*(typedef|struct|union|enum)\b", stmt):
            stmt = ""  # a function definition (static inline)
    elif ch == ";" and depth == 0:
        s = " ".join(stmt.split())
        stmt = ""
        if s.startswith(("typedef", "static")):
            continue
        m = re.search(r"\b(uvt_[A-Za-z0-9_]*)\s*\(", s)
        if m and not re.search(r"\(\s*\*\s*uvt_", s):
            names.add(m.group(1))
print("\n".join(sorted(names)))
EOP
n=$(wc -l < "$tmp/declared")
[ "$n" -gt 50 ] && ok || bad "only $n functions found in the headers"
nm -D --defined-only "$lib" | awk '$2 ~ /^[TDBRVWi]$/ { print $3 }' | sed 's/@.*//' | sort -u > "$tmp/exported"
internal=$(grep '^uvt__' "$tmp/exported" | head -n 5)
[ -z "$internal" ] && ok || bad "$(basename "$lib") exports internal symbols: $internal"
missing=$(comm -23 "$tmp/declared" "$tmp/exported" | head -n 5)
[ -z "$missing" ] && ok || bad "$(basename "$lib") does not export declared functions: $missing"
extra=$(comm -13 "$tmp/declared" "$tmp/exported" | grep -Ev '^(_init|_fini|_edata|_end|__bss_start)$' | head -n 5)
[ -z "$extra" ] && ok || bad "$(basename "$lib") exports what no header declares: $extra"
if [ -n "$mod" ]; then
    got=$(nm -D --defined-only "$mod" | awk '{ print $3 }' | grep -Ev '^(_init|_fini|_edata|_end|__bss_start)$' | tr '\n' ' ')
    [ "$got" = "uvt__oiio_module_v1 " ] && ok || bad "$(basename "$mod") exports more than its entry point: $got"
fi
echo "symbols: $passed passed, $failed failed"
[ $failed -eq 0 ]
