#!/usr/bin/env bash
# Keeps a long sweep's finished points in the repository, so that the sweep resumes from them in
# any clone (`granrheo sweep` skips a point whose summary.json says completed): collects DIR,
# then stages with `git add -f` (runs/ is ignored) DIR's sweep.json and points.csv and each done
# point's summary.json and config.toml, which are what `granrheo sweep` needs to count the point
# done and `granrheo collect` to tabulate it. The checkpoints, time series and prepared packings
# stay out. Commit afterwards.
#   scripts/keep_sweep.sh runs/jamming/phi-j-3d-16000
# Environment: GRANRHEO_BIN (build/release/src/cli/granrheo).
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:?usage: scripts/keep_sweep.sh SWEEP_DIR}
bin=${GRANRHEO_BIN:-build/release/src/cli/granrheo}
"$bin" collect "$dir"
files=("$dir/sweep.json" "$dir/points.csv")
while IFS= read -r point; do
  files+=("$point/summary.json" "$point/config.toml")
done < <(/usr/bin/python3 scripts/sweep_table.py "$dir")
git add -f -- "${files[@]}"
echo "keep_sweep.sh: staged the $(((${#files[@]} - 2) / 2)) done points of $dir"
