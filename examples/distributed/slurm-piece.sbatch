#!/bin/bash
# slurm-piece.sbatch - one piece of a uvtrace render as one task of a Slurm
# job array. Submitted by slurm-submit.sh (which also queues the assemble
# step); by hand:
#
#   sbatch --array=1-16 slurm-piece.sbatch SCENE PIECES_DIR 16 [RENDER OPTIONS...]
#
# Task K renders piece K of N into PIECES_DIR/piece-K.pfm (+ .piece sidecar).
# The scene, its textures and PIECES_DIR must be on a file system every node
# sees (or be staged there first). Use all the cores Slurm gives the task.
#SBATCH --job-name=uvtrace-piece
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --requeue
#SBATCH --output=uvtrace-piece-%A_%a.log
set -euo pipefail

if [ $# -lt 3 ]; then
    echo "usage: sbatch --array=1-N slurm-piece.sbatch SCENE PIECES_DIR N [RENDER OPTIONS...]" >&2
    exit 2
fi
scene=$1
dir=$2
n=$3
shift 3
k=${SLURM_ARRAY_TASK_ID:?"not a job array task (sbatch --array=1-$n)"}
uvtrace=${UVTRACE:-uvtrace}

mkdir -p "$dir"
exec "$uvtrace" render "$scene" -o "$dir/piece-$k.pfm" --tile "$k/$n" \
    --threads "${SLURM_CPUS_PER_TASK:-0}" --quiet "$@"
