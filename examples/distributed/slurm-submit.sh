#!/bin/bash
# slurm-submit.sh - queue a uvtrace render on a Slurm cluster as a job array
# of N pieces, and the assemble step as a job that starts only when every
# piece succeeded (--dependency=afterok).
#
#   slurm-submit.sh SCENE OUT N [RENDER OPTIONS...]
#
# Pieces go to OUT.pieces/; OUT is written by the dependent job. If a task
# fails, the assemble job never runs (Slurm marks it DependencyNeverSatisfied):
# submit the failed indices again, e.g. `sbatch --array=3,7 slurm-piece.sbatch
# SCENE OUT.pieces N ...`, then the assemble step alone (the last command
# printed). UVTRACE names uvtrace if it is not on the nodes' PATH.
set -euo pipefail

if [ $# -lt 3 ]; then
    echo "usage: slurm-submit.sh SCENE OUT N [RENDER OPTIONS...]" >&2
    exit 2
fi
scene=$1
out=$2
n=$3
shift 3
here=$(cd "$(dirname "$0")" && pwd)
uvtrace=${UVTRACE:-uvtrace}
dir=$out.pieces

pieces=$(sbatch --parsable --array="1-$n" --export=ALL "$here/slurm-piece.sbatch" "$scene" "$dir" "$n" "$@")
list=
for k in $(seq 1 "$n"); do list="$list $(printf '%q' "$dir/piece-$k.pfm")"; done
assemble="$(printf '%q' "$uvtrace") assemble -o $(printf '%q' "$out")$list"
joined=$(sbatch --parsable --dependency="afterok:${pieces%%;*}" --job-name=uvtrace-assemble \
    --output=uvtrace-assemble-%j.log --wrap "$assemble")
echo "pieces: job array $pieces (1-$n); assemble: job $joined after all of them"
echo "assemble by hand: $assemble"
