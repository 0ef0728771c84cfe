#!/bin/bash
# An animation on one big machine with GNU parallel: JOBS processes, each rendering its block
# of the frames (`--shard auto --shards JOBS` reads PARALLEL_SEQ), then the GIF.
#
#   SCENE=scenes/stratus.ron OUT=frames JOBS=8 ./frames.sh
#
# Optional: NIMBUS (default `nimbus`), THREADS per process (default 1), FLAGS (render flags).
set -euo pipefail
: "${SCENE:?set SCENE}" "${OUT:?set OUT}"
jobs="${JOBS:-$(nproc)}"
nimbus="${NIMBUS:-nimbus}"
# -N0: run the command once per input without appending the input to it.
# shellcheck disable=SC2086
seq "$jobs" | parallel --will-cite --halt now,fail=1 -j "$jobs" -N0 \
    "$nimbus" render "$SCENE" -o "$OUT" --shard auto --shards "$jobs" \
    --threads "${THREADS:-1}" ${FLAGS:-}
"$nimbus" assemble "$OUT" -o "${GIF:-$OUT/$(basename "${SCENE%.*}").gif}"
