#!/usr/bin/env bash
# tests/mutation/run.sh [NAME...] - the mutation check (`make mutate`).
#
# Copies the source tree to a temporary folder (under $TMPDIR, /tmp if
# unset), builds the test programs once per precision, checks that every
# listed test program passes on the unchanged tree, then applies each mutant
# of tests/mutation/*.mut alone (a literal text substitution, README.md
# beside this script gives the format), rebuilds only what depends on the
# changed file (make's dependencies), runs only the test programs the mutant
# names, and restores the file. A mutant is KILLED when one of its programs
# fails (non-zero exit, or killed after MUTATE_TIMEOUT seconds, a hang); it
# SURVIVES when all of them pass. A mutant whose old text does not occur
# exactly once is STALE, one that does not compile is BROKEN; both are
# failures, reported by name, like a survivor.
#
# NAME... runs only those mutants (file names without .mut). Environment:
#   MUTATE_JOBS=2      make -j for the builds (shared by the workers)
#   MUTATE_WORKERS=2   mutants tried at the same time, each in its own copy
#   MUTATE_TIMEOUT=120 seconds per test program run
#   MUTATE_ALL=1       run every listed program of a mutant, not only up to
#                      the first that kills it (to check a mutant's list)
#   MUTATE_KEEP=1      keep the temporary tree (its path is printed)
# Exit status 0 only when every mutant is killed.
set -u
export LC_ALL=C

here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
jobs=${MUTATE_JOBS:-2}
workers=${MUTATE_WORKERS:-2}
limit=${MUTATE_TIMEOUT:-120}
t_start=$(date +%s)

# ---- read the mutants ---------------------------------------------------
# Arrays indexed by mutant number.
names=() what=() file=() old=() new=() tests=() reals=()
bad=0
failures=()

parse_mutant() { # $1 = path of a .mut file
    local path=$1 name line key val have_old=0 have_new=0
    local m_what='' m_file='' m_old='' m_new='' m_tests='' m_real=''
    name=$(basename "$path" .mut)
    while IFS= read -r line || [ -n "$line" ]; do
        case $line in '#'* | '') continue ;; esac
        key=${line%%:*}
        val=${line#*:}
        val=${val# } # one separating space; the rest is verbatim
        case $key in
        what) m_what=$val ;;
        file) m_file=$val ;;
        old) if [ $have_old = 1 ]; then m_old+=$'\n'$val; else m_old=$val; have_old=1; fi ;;
        new) if [ $have_new = 1 ]; then m_new+=$'\n'$val; else m_new=$val; have_new=1; fi ;;
        tests) m_tests=$val ;;
        real) m_real=$val ;;
        *)
            echo "BROKEN   $name: unknown line '$line'"
            return 1
            ;;
        esac
    done <"$path"
    if [ -z "$m_what" ] || [ -z "$m_file" ] || [ $have_old = 0 ] || [ -z "$m_old" ] ||
        [ $have_new = 0 ] || [ -z "$m_tests" ]; then
        echo "BROKEN   $name: needs what:, file:, old: (not empty), new: and tests:"
        return 1
    fi
    if [ "$m_old" = "$m_new" ]; then
        echo "BROKEN   $name: old and new text are the same"
        return 1
    fi
    local r
    for r in ${m_real:-double}; do
        case $r in double | float) ;; *)
            echo "BROKEN   $name: real: must list double and/or float, not '$r'"
            return 1
            ;;
        esac
    done
    names+=("$name")
    what+=("$m_what")
    file+=("$m_file")
    old+=("$m_old")
    new+=("$m_new")
    tests+=("$m_tests")
    reals+=("${m_real:-double}")
}

want=" $* "
for path in "$here"/*.mut; do
    [ -e "$path" ] || continue
    n=$(basename "$path" .mut)
    if [ $# -gt 0 ] && [[ $want != *" $n "* ]]; then continue; fi
    parse_mutant "$path" || {
        bad=$((bad + 1))
        failures+=("$n (broken)")
    }
done
if [ ${#names[@]} -eq 0 ] && [ $bad -eq 0 ]; then
    echo "mutate: no mutants selected" >&2
    exit 2
fi

# ---- the temporary tree ---------------------------------------------------
work=$(mktemp -d "${TMPDIR:-/tmp}/uvt-mutate.XXXXXX") || exit 1
if [ "${MUTATE_KEEP:-0}" = 1 ]; then
    echo "mutate: tree kept in $work"
else
    trap 'rm -rf "$work"' EXIT
fi
trap 'exit 130' INT TERM
tree=$work/tree
mkdir "$tree" && (cd "$src" && tar --exclude=./build --exclude=./.git -cf - .) | (cd "$tree" && tar -xf -) || {
    echo "mutate: cannot copy the tree to $tree" >&2
    exit 1
}
log=$work/log
mkdir "$log"

# The make target of one test program in precision $1: test_x -> the binary,
# cli -> the uvtrace command (run through tests/cli/run.sh).
target_of() {
    case $2 in
    cli) echo "build/$1/uvtrace" ;;
    *) echo "build/$1/tests/$2" ;;
    esac
}

build() { # $1 = precision, rest = make targets; output to $log/make.txt
    local r=$1
    shift
    (cd "$tree" && make -j"$jobs" --no-print-directory REAL="$r" "$@") >"$log/make.txt" 2>&1
}

# Runs program $2 of precision $1 in the tree; 0 = passed.
run_test() {
    local r=$1 t=$2
    if [ "$t" = cli ]; then
        (cd "$tree" && timeout -k 5 "$limit" tests/cli/run.sh "build/$r/uvtrace") >"$log/test.txt" 2>&1
    else
        (cd "$tree" && UVT_TEXTURES=textures UVT_SPOT=textures/spot timeout -k 5 "$limit" "build/$r/tests/$t") \
            >"$log/test.txt" 2>&1
    fi
}

# ---- build once, and the baseline ---------------------------------------
for r in double float; do
    progs=()
    for i in "${!names[@]}"; do
        case " ${reals[$i]} " in *" $r "*) ;; *) continue ;; esac
        for t in ${tests[$i]}; do
            case " ${progs[*]:-} " in *" $t "*) ;; *) progs+=("$t") ;; esac
        done
    done
    [ ${#progs[@]} -eq 0 ] && continue
    targets=()
    for t in "${progs[@]}"; do
        if [ "$t" != cli ] && [ ! -f "$tree/tests/$t.c" ]; then
            echo "mutate: no test program tests/$t.c (named by a mutant)" >&2
            exit 1
        fi
        targets+=("$(target_of "$r" "$t")")
    done
    echo "mutate: building ${#progs[@]} test programs ($r)"
    if ! build "$r" "${targets[@]}"; then
        cat "$log/make.txt"
        echo "mutate: the unchanged tree does not build ($r)" >&2
        exit 1
    fi
    for t in "${progs[@]}"; do
        if ! run_test "$r" "$t"; then
            tail -n 20 "$log/test.txt"
            echo "mutate: $t ($r) fails on the unchanged tree; fix that first" >&2
            exit 1
        fi
    done
done

# ---- one mutant at a time -------------------------------------------------
# make rebuilds what is newer than its target. A mutated .c file is written
# (so it is newer than its object); a mutated header keeps its old time and
# only the sources that include it, directly or through other headers, are
# touched: the Makefile makes every object depend on every header, which
# would rebuild the whole library. Afterwards the saved copies (times kept)
# and the build folders of the snapshot are put back, so every mutant starts
# from the same built tree and compiles only its own objects.
includers() { # $1 = path relative to the tree; prints the sources that include it
    local -a todo=("$1") seen=() out=()
    local cur base f
    while [ ${#todo[@]} -gt 0 ]; do
        cur=${todo[0]}
        todo=("${todo[@]:1}")
        base=$(basename "$cur")
        for f in $(cd "$tree" && grep -l -E "^[[:space:]]*#[[:space:]]*include[[:space:]]*\"([^\"]*/)?$base\"" \
            lib/* include/*.h include/uvtrace/* cli/* tests/*.c tests/*.h examples/*.c textures/*.c 2>/dev/null); do
            case " ${seen[*]:-} " in *" $f "*) continue ;; esac
            seen+=("$f")
            case $f in *.h) todo+=("$f") ;; *) out+=("$f") ;; esac
        done
    done
    printf '%s\n' "${out[@]:-}"
}

for r in double float; do
    [ -d "$tree/build/$r" ] && cp -a "$tree/build/$r" "$work/snapshot-$r"
done

# One mutant, $1 = its number, in the worker's $tree: prints its line and
# appends "VERDICT NAME" to $results.
one_mutant() {
    local i=$1 name rel f orig o rest count mutated verdict by t0 r t rc bst g
    local -a touched targets
    name=${names[$i]}
    rel=${file[$i]}
    f=$tree/$rel
    if [ ! -f "$f" ]; then
        echo "STALE    $name: $rel does not exist"
        echo "stale $name" >>"$results"
        return
    fi
    # The file's exact bytes (the x keeps trailing newlines).
    orig=$(cat "$f" && printf x)
    orig=${orig%x}
    o=${old[$i]}
    rest=${orig//"$o"/}
    count=$(((${#orig} - ${#rest}) / ${#o}))
    if [ "$count" -ne 1 ]; then
        echo "STALE    $name: the old text occurs $count times in $rel, not once: '$o'"
        echo "stale $name" >>"$results"
        return
    fi
    mutated=${orig/"$o"/"${new[$i]}"}
    touched=()
    case $rel in *.h) mapfile -t touched < <(includers "$rel") ;; esac
    rm -rf "$save" && mkdir -p "$save"
    for g in "$rel" "${touched[@]}"; do
        [ -n "$g" ] && mkdir -p "$save/$(dirname "$g")" && cp -p "$tree/$g" "$save/$g"
    done
    verdict=survived
    by=''
    t0=$(date +%s)
    for r in ${reals[$i]}; do
        printf '%s' "$mutated" >"$f"
        case $rel in *.h)
            touch -r "$save/$rel" "$f"
            for g in "${touched[@]}"; do [ -n "$g" ] && touch "$tree/$g"; done
            ;;
        esac
        targets=()
        for t in ${tests[$i]}; do targets+=("$(target_of "$r" "$t")"); done
        build "$r" "${targets[@]}"
        bst=$?
        if [ $bst -eq 0 ]; then
            for t in ${tests[$i]}; do
                run_test "$r" "$t"
                rc=$?
                if [ $rc -ne 0 ]; then
                    verdict=killed
                    if [ $rc -eq 124 ] || [ $rc -eq 137 ]; then by+=" $t/$r(timeout)"; else by+=" $t/$r"; fi
                    [ "${MUTATE_ALL:-0}" = 1 ] || break
                fi
            done
        fi
        # Back to the snapshot: sources with their times, then the build.
        for g in "$rel" "${touched[@]}"; do [ -n "$g" ] && cp -p "$save/$g" "$tree/$g"; done
        rm -rf "$tree/build/$r" && cp -a "$work/snapshot-$r" "$tree/build/$r"
        if [ $bst -ne 0 ]; then
            grep -m 5 -E 'error' "$log/make.txt" | sed 's/^/         /'
            verdict=broken
            break
        fi
        if [ $verdict = killed ] && [ "${MUTATE_ALL:-0}" != 1 ]; then break; fi
    done
    case $verdict in
    killed) echo "killed   $name by$by ($(($(date +%s) - t0)) s)" ;;
    survived) echo "SURVIVED $name: ${what[$i]} ($rel; ran ${tests[$i]} in ${reals[$i]})" ;;
    broken) echo "BROKEN   $name: the mutated $rel does not build" ;;
    esac
    echo "$verdict $name" >>"$results"
}

# Workers: each has its own copy of the built tree and takes every
# workers-th mutant; the per-mutant builds share the make jobs.
n=${#names[@]}
[ "$workers" -gt "$n" ] && workers=$n
[ "$workers" -lt 1 ] && workers=1
jobs=$((jobs / workers))
[ "$jobs" -lt 1 ] && jobs=1
for ((w = 1; w < workers; w++)); do cp -a "$work/tree" "$work/tree$w"; done
pids=()
for ((w = 0; w < workers; w++)); do
    (
        if [ $w -gt 0 ]; then tree=$work/tree$w; fi
        log=$work/log$w
        save=$work/save$w
        results=$work/results$w
        mkdir -p "$log"
        : >"$results"
        for ((i = w; i < n; i += workers)); do one_mutant "$i"; done
    ) &
    pids+=($!)
done
trap 'kill "${pids[@]}" 2>/dev/null; exit 130' INT TERM
wait

killed=0 survived=0
for ((w = 0; w < workers; w++)); do
    while read -r verdict name; do
        case $verdict in
        killed) killed=$((killed + 1)) ;;
        survived)
            survived=$((survived + 1))
            failures+=("$name (survived)")
            ;;
        *) failures+=("$name ($verdict)") ;;
        esac
    done <"$work/results$w"
done

secs=$(($(date +%s) - t_start))
total=$((${#names[@]} + bad))
echo "mutate: $total mutants, $killed killed, $survived survived, $((total - killed - survived)) stale or broken, ${secs} s"
if [ ${#failures[@]} -gt 0 ]; then
    printf 'mutate: FAILED: %s\n' "${failures[@]}"
    exit 1
fi
exit 0
