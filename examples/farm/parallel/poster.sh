#!/bin/bash
# One huge frame on one big machine with GNU parallel: JOBS processes, each drawing its share of
# frame FRAME's points into a part in PARTS (`--points-shard auto --shards JOBS`), then the
# merge into POSTER. (Threads in one process do the same with less memory; parts also let the
# processes run on machines that share PARTS, with `parallel -S`.)
#
#   SCENE=scenes/stratus.ron FRAME=48 PARTS=parts POSTER=stratus.png JOBS=4 ./poster.sh
set -euo pipefail
: "${SCENE:?set SCENE}" "${FRAME:?set FRAME}" "${PARTS:?set PARTS}" "${POSTER:?set POSTER}"
jobs="${JOBS:-$(nproc)}"
nimbus="${NIMBUS:-nimbus}"
# shellcheck disable=SC2086
seq "$jobs" | parallel --will-cite --halt now,fail=1 -j "$jobs" -N0 \
    "$nimbus" render "$SCENE" --frame "$FRAME" --points-shard auto --shards "$jobs" \
    -o "$PARTS" --threads "${THREADS:-1}" ${FLAGS:-}
"$nimbus" merge "$PARTS" -o "$POSTER"
