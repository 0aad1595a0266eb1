#!/usr/bin/env bash
# The jamming rheology of the paper's 3D mixture (docs/rheology.md): the sweeps
# studies/rheology/amplitude-3d.toml and linear-3d.toml (G' and G'' against gamma0 at six
# densities, down to the linear regime), low-frequency-3d.toml (the same at omega ten times
# lower), flow-curves-3d.toml (steady shear over four decades of rate at twelve densities) and
# model-check-3d.toml (the Fig. 2 loop at omega = 1e-1), each resumed where an earlier run left
# it, then scripts/rheology_fit.py on them, the figures docs/figures/rheology-{amplitude,flow}.png,
# and scripts/rheology_model.py (the paper's model with measured parameters against the DEM
# loops, into RHEOLOGY_DIR/rheology-model.md). Prints the wall time.
#
# Environment: RHEOLOGY_DIR (runs/rheology), GRANRHEO_BIN (build/release/src/cli/granrheo),
# JOBS (points at once; default: the cores), PACKINGS (runs/packings: the prepared packings,
# shared with the other studies: granrheo sweep --packings).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${GRANRHEO_BIN:-build/release/src/cli/granrheo}
out=${RHEOLOGY_DIR:-runs/rheology}
start=$(date +%s)
jobs=()
[ -n "${JOBS:-}" ] && jobs=(--jobs "$JOBS")
for study in amplitude-3d linear-3d low-frequency-3d flow-curves-3d model-check-3d; do
  "$bin" sweep "studies/rheology/$study.toml" --out "$out/$study" \
    --packings "${PACKINGS:-runs/packings}" "${jobs[@]}"
done
/usr/bin/python3 scripts/rheology_fit.py amplitude "$out/amplitude-3d" "$out/linear-3d" \
  --low "$out/low-frequency-3d"
/usr/bin/python3 scripts/rheology_fit.py flow "$out/flow-curves-3d"
mkdir -p docs/figures
cp "$out/amplitude-3d/rheology-amplitude.png" docs/figures/rheology-amplitude.png
cp "$out/flow-curves-3d/rheology-flow.png" docs/figures/rheology-flow.png
/usr/bin/python3 scripts/rheology_model.py "$out" --bin "$bin" | tee "$out/rheology-model.md"
echo "make rheology: $(($(date +%s) - start)) s"
