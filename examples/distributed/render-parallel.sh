#!/usr/bin/env bash
# render-parallel.sh - one uvtrace render cut into pieces and run by GNU
# parallel, on this machine's cores or on other hosts over ssh, then put
# back together with `uvtrace assemble`. The result is bit for bit what a
# single `uvtrace render` writes. See README.md beside this file.
#
#   render-parallel.sh [-j JOBS] [-n PIECES] [-S HOSTS] [-k] SCENE OUT [RENDER OPTIONS...]
#
#   -j JOBS    jobs at a time on each host (default: one per core, -j 100%)
#   -n PIECES  how many pieces (--tile K/PIECES); at most ceil(height / 32)
#              (default 8)
#   -S HOSTS   GNU parallel's --sshlogin list, e.g. ':,alice@node1,4/node2'
#              (':' is this machine, '4/' limits a host to 4 jobs); each host
#              needs uvtrace on its PATH (or UVTRACE set to a path valid there)
#              and the scene with its textures at the same path
#   -k         keep the pieces (OUT.pieces/) after assembling
#
# The render options (--spp, --aov, --size, --threads ...) are passed on to
# every piece. UVTRACE names the uvtrace program (default: uvtrace). A
# failed piece is run again up to 3 times (--retries), on any host: a piece
# is a pure function of the scene, the options and K/N.
set -euo pipefail

usage() {
    sed -n '8,21s/^# \{0,1\}//p' "$0" >&2
    exit 2
}

uvtrace=${UVTRACE:-uvtrace}
jobs=100%
pieces=8
hosts=
keep=0
while getopts "j:n:S:kh" opt; do
    case $opt in
    j) jobs=$OPTARG ;;
    n) pieces=$OPTARG ;;
    S) hosts=$OPTARG ;;
    k) keep=1 ;;
    *) usage ;;
    esac
done
shift $((OPTIND - 1))
[ $# -ge 2 ] || usage
scene=$1
out=$2
shift 2
case $pieces in '' | *[!0-9]* | 0) echo "render-parallel.sh: -n wants a positive integer" >&2; exit 2 ;; esac
command -v parallel >/dev/null 2>&1 || { echo "render-parallel.sh: GNU parallel is not installed (apt-get install parallel)" >&2; exit 1; }

# The pieces go to a folder next to OUT (kept relative when OUT is, so that
# on a remote host they land under its working directory too).
work=$out.pieces
mkdir -p "$work"
rm -f "$work"/piece-*.pfm "$work"/piece-*.pfm.piece

# One job = one shell command; every user-given word is quoted with %q so
# that spaces and quotes survive the trip through parallel (and ssh).
q() {
    local s
    s=$(printf '%q ' "$@")
    printf '%s' "${s% }"
}
job="mkdir -p $(q "$work") && $(q "$uvtrace") render $(q "$scene") -o $(q "$work")/piece-{}.pfm --tile {}/$pieces --quiet $(q "$@")"

remote=()
if [ -n "$hosts" ]; then
    # Run in the same working directory path on every host, bring each piece
    # and its sidecar back, and delete them there afterwards.
    remote=(--sshlogin "$hosts" --workdir . --return "$work/piece-{}.pfm"
            --return "$work/piece-{}.pfm.piece" --cleanup)
fi

seq 1 "$pieces" | parallel --jobs "$jobs" --retries 3 --halt now,fail=1 \
    --joblog "$work/joblog" "${remote[@]}" "$job"

pieces_list=()
for k in $(seq 1 "$pieces"); do pieces_list+=("$work/piece-$k.pfm"); done
"$uvtrace" assemble -o "$out" "${pieces_list[@]}"
if [ $keep -eq 0 ]; then rm -rf "$work"; fi
