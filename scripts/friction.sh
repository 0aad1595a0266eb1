#!/usr/bin/env bash
# The frictional runs behind docs/friction.md, one after another on one thread: 3D spheres,
# N = 4000, phi = 0.67, one packing (seed 1), linear-friction with the issue's LAMMPS parameters
# (kt = 2/7, eta_t = 1/2, mu = 0.5 unless said).
#   dt/       the time-step series at gamma0 = 1, omega = 1e-2, 1.25 cycles (0.25 transient):
#             dt = 0.2 with 1, 2 (the default) and 3 corrections, 0.1 with 1 and 2, 0.05 and
#             0.025 with 2.
#   fig2/     the paper's Fig. 2 protocol (gamma0 = 1, omega = 1e-1, 1e-2, 1e-3, one transient
#             and FRICTION_MEASURED_CYCLES measured cycles) at mu = 0 (the frictionless law),
#             0.1 and 1.
# Then scripts/friction_tables.py prints the tables of docs/friction.md. Each run resumes if
# stopped (a run directory with a checkpoint); each run's time is printed as it ends.
#
# Environment: FRICTION_DIR (runs/friction), FRICTION_MEASURED_CYCLES (3), FRICTION_PARTS
# ("dt fig2": which of the two to run, e.g. one per core), GRANRHEO_BIN
# (build/release/src/cli/granrheo).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${GRANRHEO_BIN:-build/release/src/cli/granrheo}
out=${FRICTION_DIR:-runs/friction}
measured=${FRICTION_MEASURED_CYCLES:-3}
parts=${FRICTION_PARTS:-dt fig2}
mkdir -p "$out"
seconds_since() { awk -v now="$(date +%s%N)" -v then="$1" 'BEGIN { printf "%.1f", (now - then) / 1e9 }'; }
start=$(date +%s%N)
# One run into $1 with the remaining arguments; a finished run is kept, a stopped one resumed.
run() {
  local dir=$1
  shift
  local run_start
  run_start=$(date +%s%N)
  if [[ -f $dir/summary.json ]]; then
    return
  elif [[ -f $dir/checkpoint.bin || -f $dir/sample-0/checkpoint.bin ]]; then
    "$bin" run --quiet --resume "$dir" --threads 1
  else
    "$bin" run --quiet --overwrite --threads 1 --out "$dir" --set system.dimension=3 \
      --set system.phi=0.67 --set system.n=4000 --set shear.gamma0=1 "$@"
  fi
  echo "  $dir: $(seconds_since "$run_start") s"
}
for case in "0.2 1" "0.2 2" "0.2 3" "0.1 1" "0.1 2" "0.05 2" "0.025 2"; do
  [[ " $parts " == *" dt "* ]] || break
  read -r dt corrections <<< "$case"
  run "$out/dt/dt$dt-c$corrections" --set contact.law=linear-friction --set integrator.dt="$dt" \
    --set integrator.velocity_corrections="$corrections" --set shear.omega=0.01 \
    --set shear.cycles=1.25 --set shear.transient_cycles=0.25
done
for omega in 1e-1 1e-2 1e-3; do
  [[ " $parts " == *" fig2 "* ]] || break
  cycles=(--set shear.omega="$omega" --set shear.cycles=$((measured + 1))
    --set shear.transient_cycles=1)
  run "$out/fig2/mu0/omega$omega" "${cycles[@]}"
  for mu in 0.1 1; do
    run "$out/fig2/mu$mu/omega$omega" --set contact.law=linear-friction --set contact.mu="$mu" \
      "${cycles[@]}"
  done
done
echo "granrheo friction: $(seconds_since "$start") s in all"
