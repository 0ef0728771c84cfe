#!/bin/bash
# An animation on a Slurm cluster: an array of SHARDS tasks, each rendering its block of the
# frames into OUT (a directory every node sees), then one job, started only when every task
# succeeded, that assembles the GIF.
#
#   SCENE=scenes/stratus.ron OUT=/shared/stratus SHARDS=8 ./submit-frames.sh
#
# Optional: NIMBUS (the nimbus binary, default `nimbus` on PATH), CPUS (cores per task,
# default 2), FLAGS (more render flags, e.g. "--iterations 1e9"), GIF (default OUT/<stem>.gif).
# Prints the assemble job's id last.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
: "${SCENE:?set SCENE to the scene file}" "${OUT:?set OUT to a directory every node sees}"
export SCENE OUT
frames=$(sbatch --parsable --array="1-${SHARDS:-8}" --cpus-per-task="${CPUS:-2}" \
    "$here/render-frames.sbatch")
gif=$(sbatch --parsable --dependency="afterok:${frames%%;*}" "$here/assemble.sbatch")
echo "frames: array job $frames; GIF: job $gif (runs when every frame task succeeded)" >&2
echo "$gif"
