#!/usr/bin/env bash
# The jamming point of the paper's 3D mixture (docs/jamming.md): the sweep
# studies/jamming/phi-j-3d.toml (P and Z at rest against phi, 8 packings per phi, N = 4000),
# resumed where an earlier run left it, then the fits of scripts/jamming_fit.py and the figure
# docs/figures/jamming-3d.png. Prints the wall time.
#
# Environment: JAMMING_DIR (runs/jamming), GRANRHEO_BIN (build/release/src/cli/granrheo),
# JOBS (points at once; default: the cores), PACKINGS (runs/packings: the prepared packings,
# shared with the other studies: granrheo sweep --packings).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${GRANRHEO_BIN:-build/release/src/cli/granrheo}
out=${JAMMING_DIR:-runs/jamming}
start=$(date +%s)
jobs=()
[ -n "${JOBS:-}" ] && jobs=(--jobs "$JOBS")
"$bin" sweep studies/jamming/phi-j-3d.toml --out "$out/phi-j-3d" \
  --packings "${PACKINGS:-runs/packings}" "${jobs[@]}"
/usr/bin/python3 scripts/jamming_fit.py "$out/phi-j-3d"
mkdir -p docs/figures
cp "$out/phi-j-3d/jamming.png" docs/figures/jamming-3d.png
echo "make jamming: $(($(date +%s) - start)) s"
