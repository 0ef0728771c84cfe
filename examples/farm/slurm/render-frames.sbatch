#!/bin/bash
# One task of the frames array: `--shard auto` takes its block from SLURM_ARRAY_TASK_ID,
# SLURM_ARRAY_TASK_COUNT, _MIN and _STEP (any range, e.g. --array=0-7 or --array=1-15:2; an
# index list such as --array=1,3,7 is refused). Submitted by submit-frames.sh.
#SBATCH --job-name=nimbus-frames
#SBATCH --output=nimbus-frames-%A_%a.out
set -euo pipefail
# FLAGS is a list of words on purpose.
# shellcheck disable=SC2086
"${NIMBUS:-nimbus}" render "$SCENE" -o "$OUT" --shard auto \
    --threads "${SLURM_CPUS_PER_TASK:-1}" ${FLAGS:-}
