#!/usr/bin/env bash
# Reproduces the figures of Otsuki & Hayakawa (oscillatory shear of jammed frictionless grains):
#   Fig. 1  DEM, gamma0 = 1e-4, omega = 1e-1, 1e-2, 1e-3
#   Fig. 2  DEM, gamma0 = 1,    omega = 1e-1, 1e-2, 1e-3, 1e-4
#   Fig. 3  the paper's model (G = 0.02, eta' = 0.06, gamma_c = 0.06) under the Fig. 2 protocol
# at N = 4000 for 3D spheres at phi = 0.67 (the default) and 2D disks at phi = 0.87, then the
# Kelvin-Voigt fits at gamma0 = 1e-4, the paper's model fitted to the DEM runs of Fig. 2, and the
# figures (PNG and PDF) in $PAPER_DIR/figures, with a snapshot of a sheared 2D packing and its
# contact-force network.
#
# Environment: PAPER_DIR (runs/paper), PAPER_MEASURED_CYCLES (3, after 1 transient cycle),
# PAPER_JOBS (parallel runs, one thread each; default: the number of cores), PAPER_N (4000),
# GRANRHEO_BIN (build/release/src/cli/granrheo).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${GRANRHEO_BIN:-build/release/src/cli/granrheo}
out=${PAPER_DIR:-runs/paper}
measured=${PAPER_MEASURED_CYCLES:-3}
jobs=${PAPER_JOBS:-$(nproc)}
n=${PAPER_N:-4000}
cycles=$((measured + 1))
mkdir -p "$out"
start=$(date +%s)

# One line per DEM run: directory and --set arguments; slowest first so the cores stay busy.
plan=$(mktemp)
for omega in 1e-4 1e-3 1e-2 1e-1; do
  for dim in 3 2; do
    phi=$([ "$dim" = 3 ] && echo 0.67 || echo 0.87)
    echo "$out/fig2-${dim}d/omega$omega --set system.dimension=$dim --set system.phi=$phi" \
         "--set system.n=$n --set shear.gamma0=1 --set shear.omega=$omega" \
         "--set shear.cycles=$cycles --set shear.transient_cycles=1" >> "$plan"
    if [ "$omega" != 1e-4 ]; then
      echo "$out/fig1-${dim}d/omega$omega --set system.dimension=$dim --set system.phi=$phi" \
           "--set system.n=$n --set shear.gamma0=1e-4 --set shear.omega=$omega" \
           "--set shear.cycles=$cycles --set shear.transient_cycles=1" >> "$plan"
    fi
  done
done
echo "granrheo paper: $(wc -l < "$plan") DEM runs, $jobs at a time, logs in $out/*.log"
# Each run on one thread: independent runs on separate cores scale best at N = 4000.
xargs -P "$jobs" -L 1 sh -c 'dir=$1; shift; mkdir -p "$dir";
  '"$bin"' run --quiet --overwrite --threads 1 --out "$dir" "$@" > "$dir.log" 2>&1 \
    && echo "  done $dir" || { echo "  FAILED $dir (see $dir.log)"; exit 255; }' sh < "$plan"
rm -f "$plan"

for omega in 1e-1 1e-2 1e-3 1e-4; do
  "$bin" model --quiet --model otsuki-hayakawa --out "$out/fig3/omega$omega" \
    --set shear.gamma0=1 --set shear.omega="$omega" --set shear.cycles="$cycles" \
    --set shear.transient_cycles=1
done

# --offset: a single packing carries a residual shear stress S0 (about 1e-4 in 3D at N = 4000),
# as large as the whole response at gamma0 = 1e-4.
for dim in 3 2; do
  "$bin" fit "$out"/fig2-${dim}d/omega*/ --offset --model otsuki-hayakawa \
    --out "$out/fit-otsuki-hayakawa-${dim}d.json" > "$out/fit-otsuki-hayakawa-${dim}d.txt"
  "$bin" fit "$out/fig2-${dim}d/omega1e-3/" "$out/fig2-${dim}d/omega1e-4/" --offset \
    --model otsuki-hayakawa --out "$out/fit-otsuki-hayakawa-low-omega-${dim}d.json" \
    > "$out/fit-otsuki-hayakawa-low-omega-${dim}d.txt"
  "$bin" fit "$out"/fig1-${dim}d/omega*/ --offset --model kelvin-voigt \
    --out "$out/fit-kelvin-voigt-${dim}d.json" > "$out/fit-kelvin-voigt-${dim}d.txt"
done

# The grains: a 2D packing at gamma = 1 on the first rise, with its contact-force network.
"$bin" run --quiet --overwrite --out "$out/snapshot-2d" --set system.dimension=2 --set system.phi=0.87 \
  --set system.n="$n" --set shear.cycles=0.25 --set shear.transient_cycles=0 \
  --set output.trajectory_every=785
/usr/bin/python3 scripts/paper_figures.py "$out"
mkdir -p "$out/figures"
/usr/bin/python3 scripts/snapshot.py "$out/snapshot-2d/trajectory.xyz" \
  --out "$out/figures/snapshot-2d.png"
echo "granrheo paper: finished in $(( $(date +%s) - start )) s; figures in $out/figures"
