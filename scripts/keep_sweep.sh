#!/usr/bin/env bash
# Keeps a long sweep's finished points in the repository, so that the sweep goes on from them in
# any clone (`granrheo sweep` skips a point whose summary.json says completed): collects DIR
# (relative to the repository root), then stages with `git add -f` (runs/ is ignored) DIR's
# sweep.json and points.csv and each done point's summary.json, which is what the sweep reads to
# skip the point and `granrheo collect` to tabulate it, with its config.toml as the record of
# what ran. The checkpoints, time series and prepared packings stay out, so a point unfinished
# at the commit starts over in the clone. Commit afterwards.
#   scripts/keep_sweep.sh runs/jamming/phi-j-3d-16000
# Environment: GRANRHEO_BIN (build/release/src/cli/granrheo).
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:?usage: scripts/keep_sweep.sh SWEEP_DIR}
bin=${GRANRHEO_BIN:-build/release/src/cli/granrheo}
# collect exits 1 when some points are not done, which is the case this script is for.
rc=0
"$bin" collect "$dir" || rc=$?
[ "$rc" -le 1 ] || exit "$rc"
points=$(/usr/bin/python3 scripts/sweep_table.py "$dir")
files=("$dir/sweep.json" "$dir/points.csv")
while IFS= read -r point; do
  [ -n "$point" ] && files+=("$point/summary.json" "$point/config.toml")
done <<< "$points"
git --literal-pathspecs add -f -- "${files[@]}"
echo "keep_sweep.sh: staged the $(((${#files[@]} - 2) / 2)) done points of $dir"
