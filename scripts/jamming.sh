#!/usr/bin/env bash
# The jamming point of the paper's mixture (docs/jamming.md): P and Z at rest against phi,
# 8 packings per phi, from the sweeps of studies/jamming/ (each resumed where an earlier run left
# it): 3D at N = 4000 (phi-j-3d.toml with phi-j-3d-near.toml, close to phi_J, fitted together),
# 2D at N = 4000 (phi-j-2d.toml with phi-j-2d-near.toml) and 3D at N = 16000
# (phi-j-3d-16000.toml with phi-j-3d-16000-near.toml, the longest), each followed by its fit
# (scripts/jamming_fit.py), whose jamming-fit.json in phi-j-3d/ and phi-j-2d/ give make rheology
# its phi_J, and its tables and figure: the <!-- jamming:{3d,2d,3d-16000}-... --> blocks of
# docs/jamming.md and docs/figures/jamming-{3d,2d,3d-16000}.png.
# Prints the wall time.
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
sweep() {
  "$bin" sweep "studies/jamming/$1.toml" --out "$out/$1" --packings "${PACKINGS:-runs/packings}" \
    "${jobs[@]}"
}
# Each system is fitted as soon as its sweeps are done, so the N = 4000 fits (which make rheology
# needs) never wait on the N = 16000 sweeps, the longest by far.
# The docs' tables and figures are those of the default directory, as for make paper and
# make validation: a JAMMING_DIR elsewhere leaves docs/ as it is.
fit() {
  local fill=()
  [ -z "${JAMMING_DIR:-}" ] && fill=(--fill docs/jamming.md)
  /usr/bin/python3 scripts/jamming_fit.py "$out/$1" "$out/$1-near" --section "${1#phi-j-}" \
    "${fill[@]}"
  if [ -z "${JAMMING_DIR:-}" ]; then
    cp "$out/$1/jamming.png" "docs/figures/jamming-${1#phi-j-}.png"
  fi
}
mkdir -p docs/figures
for system in phi-j-3d phi-j-2d phi-j-3d-16000; do
  sweep "$system"
  sweep "$system-near"
  fit "$system"
done
echo "make jamming: $(($(date +%s) - start)) s"
