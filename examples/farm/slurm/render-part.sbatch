#!/bin/bash
# One task of the poster array: `--points-shard auto` draws this task's share of the frame's
# points (from the SLURM_ARRAY_TASK_* variables) into PARTS/<stem>_NNNNN.part-I-of-N.nhist.
# Submitted by submit-poster.sh.
#SBATCH --job-name=nimbus-part
#SBATCH --output=nimbus-part-%A_%a.out
set -euo pipefail
# shellcheck disable=SC2086
"${NIMBUS:-nimbus}" render "$SCENE" --frame "$FRAME" --points-shard auto -o "$PARTS" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" ${FLAGS:-}
