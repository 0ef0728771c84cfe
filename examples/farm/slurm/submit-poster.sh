#!/bin/bash
# One huge frame on a Slurm cluster: an array of SHARDS tasks, each drawing its share of frame
# FRAME's points into a histogram part in PARTS (a directory every node sees), then one job,
# started only when every task succeeded, that merges the parts into POSTER, the same PNG a
# single machine's `render --frame FRAME` writes.
#
#   SCENE=scenes/stratus.ron FRAME=48 PARTS=/shared/parts POSTER=/shared/stratus.png \
#   SHARDS=16 FLAGS="--size 16384x4096 --iterations 1e11" ./submit-poster.sh
#
# Optional: NIMBUS, CPUS (cores per task, default 2), FLAGS (render flags: the same on every
# task). Prints the merge job's id last.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
: "${SCENE:?set SCENE}" "${FRAME:?set FRAME}" "${PARTS:?set PARTS}" "${POSTER:?set POSTER}"
export SCENE FRAME PARTS POSTER
parts=$(sbatch --parsable --array="1-${SHARDS:-16}" --cpus-per-task="${CPUS:-2}" \
    "$here/render-part.sbatch")
merge=$(sbatch --parsable --dependency="afterok:${parts%%;*}" "$here/merge.sbatch")
echo "parts: array job $parts; merge: job $merge (runs when every part succeeded)" >&2
echo "$merge"
