#!/usr/bin/env bash
# The jamming rheology of the paper's mixture (docs/rheology.md), in 3D and then in 2D: the
# sweeps studies/rheology/amplitude-<d>d.toml and linear-<d>d.toml (G' and G'' against gamma0 at
# six densities, down to the linear regime), low-frequency-<d>d.toml (the same at omega ten
# times lower), flow-curves-<d>d.toml (steady shear over four decades of rate on both sides
# of phi_J), model-check-<d>d.toml (the Fig. 2 loop at omega = 1e-1) and transient-<d>d.toml
# (the linear regime next to phi_J after longer starts), each resumed where an earlier run left
# it; then scripts/rheology_fit.py on them with phi_J from the jamming fit of that dimension
# (docs/jamming.md: JAMMING_DIR/phi-j-<d>d/jamming-fit.json, made by `make jamming`), the
# figures docs/figures/rheology-{amplitude,flow}{,-2d}.png, and
# scripts/rheology_model.py (the paper's model with measured parameters against the DEM loops,
# into RHEOLOGY_DIR/rheology-model{,-2d}.md). Prints the wall time.
#
# Environment: RHEOLOGY_DIR (runs/rheology), JAMMING_DIR (runs/jamming), RHEOLOGY_DIMENSIONS
# ("3 2", "3" or "2"), GRANRHEO_BIN (build/release/src/cli/granrheo), JOBS (points at once;
# default: the cores), PACKINGS (runs/packings: the prepared packings, shared with the other
# studies: granrheo sweep --packings).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${GRANRHEO_BIN:-build/release/src/cli/granrheo}
out=${RHEOLOGY_DIR:-runs/rheology}
jamming=${JAMMING_DIR:-runs/jamming}
dimensions=${RHEOLOGY_DIMENSIONS:-3 2}
start=$(date +%s)
jobs=()
[ -n "${JOBS:-}" ] && jobs=(--jobs "$JOBS")
for d in $dimensions; do
  case $d in 2 | 3) ;; *) echo "rheology.sh: RHEOLOGY_DIMENSIONS: $d is not 2 or 3" >&2; exit 2 ;; esac
  fit="$jamming/phi-j-${d}d/jamming-fit.json"
  if [ ! -f "$fit" ]; then
    echo "rheology.sh: $fit is missing: the ${d}D rheology takes phi_J from the jamming fit;" \
      "run make jamming, or its ${d}D sweep and scripts/jamming_fit.py (docs/jamming.md)" >&2
    exit 2
  fi
done
mkdir -p docs/figures
for d in $dimensions; do
  studies=(amplitude-${d}d linear-${d}d low-frequency-${d}d flow-curves-${d}d model-check-${d}d
    transient-${d}d)
  for study in "${studies[@]}"; do
    "$bin" sweep "studies/rheology/$study.toml" --out "$out/$study" \
      --packings "${PACKINGS:-runs/packings}" "${jobs[@]}"
  done
  fit="$jamming/phi-j-${d}d/jamming-fit.json"
  /usr/bin/python3 scripts/rheology_fit.py amplitude "$out/amplitude-${d}d" "$out/linear-${d}d" \
    --low "$out/low-frequency-${d}d" --jamming "$fit"
  /usr/bin/python3 scripts/rheology_fit.py flow "$out/flow-curves-${d}d" --jamming "$fit"
  suffix=$([ "$d" = 2 ] && echo -2d || true)
  cp "$out/amplitude-${d}d/rheology-amplitude.png" "docs/figures/rheology-amplitude$suffix.png"
  cp "$out/flow-curves-${d}d/rheology-flow.png" "docs/figures/rheology-flow$suffix.png"
  /usr/bin/python3 scripts/rheology_model.py "$out" --dimension "$d" --bin "$bin" \
    | tee "$out/rheology-model$suffix.md"
done
echo "make rheology: $(($(date +%s) - start)) s"
