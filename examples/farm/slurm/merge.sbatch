#!/bin/bash
# After the poster array: every part added up and tone-mapped into POSTER (refused, with no
# PNG written, if a part is missing, twice there, truncated or of another set).
#SBATCH --job-name=nimbus-merge
#SBATCH --output=nimbus-merge-%j.out
set -euo pipefail
"${NIMBUS:-nimbus}" merge "$PARTS" -o "$POSTER"
