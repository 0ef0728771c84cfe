#!/bin/bash
# After the frames array: the GIF from every task's frames (refused if a frame is missing).
#SBATCH --job-name=nimbus-assemble
#SBATCH --output=nimbus-assemble-%j.out
set -euo pipefail
stem="$(basename "${SCENE%.*}")"
"${NIMBUS:-nimbus}" assemble "$OUT" -o "${GIF:-$OUT/$stem.gif}"
