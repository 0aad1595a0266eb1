#!/usr/bin/env bash
# The paper's Fig. 2 alone, the benchmark of a whole figure: 3D spheres, N = 4000, phi = 0.67,
# gamma0 = 1, omega = 1e-1, 1e-2, 1e-3, 1e-4, FIG2_MEASURED_CYCLES measured cycles (3) after one
# transient cycle, then the Lissajous figure in $FIG2_DIR/figures (fig2-3d.png and the slow
# panel fig2-3d-slow.png). Prints the wall time of the whole (runs and figure).
#
# The runs go one after another, slowest first, each on FIG2_THREADS threads (default: the
# number of cores): the omega = 1e-4 run alone is nine tenths of the steps, so it must have
# every core.
#
# Environment: FIG2_DIR (runs/fig2), FIG2_MEASURED_CYCLES (3), FIG2_THREADS (nproc),
# GRANRHEO_BIN (build/release/src/cli/granrheo).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${GRANRHEO_BIN:-build/release/src/cli/granrheo}
out=${FIG2_DIR:-runs/fig2}
measured=${FIG2_MEASURED_CYCLES:-3}
threads=${FIG2_THREADS:-$(nproc)}
mkdir -p "$out"
seconds_since() { awk -v now="$(date +%s%N)" -v then="$1" 'BEGIN { printf "%.1f", (now - then) / 1e9 }'; }
start=$(date +%s%N)
for omega in 1e-4 1e-3 1e-2 1e-1; do
  run_start=$(date +%s%N)
  "$bin" run --quiet --overwrite --threads "$threads" --out "$out/fig2-3d/omega$omega" \
    --set system.dimension=3 --set system.phi=0.67 --set system.n=4000 \
    --set shear.gamma0=1 --set shear.omega="$omega" --set shear.cycles=$((measured + 1)) \
    --set shear.transient_cycles=1
  echo "  omega = $omega: $(seconds_since "$run_start") s"
done
/usr/bin/python3 scripts/paper_figures.py "$out" > /dev/null
echo "granrheo fig2: $(seconds_since "$start") s in all; figures in $out/figures"
