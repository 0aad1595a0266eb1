#!/usr/bin/env bash
# Every protocol on the paper's system (3D spheres, N = 4000, phi = 0.67, one packing, seed 1),
# its figures and the Herschel-Bulkley fit of the flow curve (docs/protocols.md):
#   oscillatory       gamma0 = 1, omega = 1e-2, 2 cycles (1 transient): the Lissajous curve
#   rest              gamma0 = 0 for one period of omega = 1e-2: the residual stress
#   steady            rates 1e-1 ... 1e-4 to strain 2 (0.5 transient): the flow curve
#   relaxation        a step to gamma0 = 0.01 over t = 10, held for t = 2000: G(t)
#   amplitude-sweep   gamma0 = 1e-3 ... 1 (7 points), omega = 0.1, 3 cycles each (1 transient)
#   frequency-sweep   omega = 0.1 ... 1e-3 (5 points), gamma0 = 0.01, 3 cycles each (1 transient)
# Two lanes, one thread each, the longest runs first. Prints each run's time and the whole.
#
# Environment: PROTOCOLS_DIR (runs/protocols), GRANRHEO_BIN (build/release/src/cli/granrheo).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${GRANRHEO_BIN:-build/release/src/cli/granrheo}
out=${PROTOCOLS_DIR:-runs/protocols}
mkdir -p "$out/figures"
seconds_since() { awk -v now="$(date +%s%N)" -v then="$1" 'BEGIN { printf "%.1f", (now - then) / 1e9 }'; }
start=$(date +%s%N)
common=(--quiet --overwrite --threads 1 --set system.dimension=3 --set system.phi=0.67
  --set system.n=4000)

runs=(
  "frequency-sweep|--set shear.protocol=frequency-sweep --set shear.omega_max=0.1 --set shear.omega_min=1e-3 --set shear.points=5 --set shear.gamma0=0.01 --set shear.cycles=3 --set shear.transient_cycles=1"
  "steady/rate1e-4|--set shear.protocol=steady --set shear.rate=1e-4 --set shear.strain=2 --set shear.transient_strain=0.5"
  "steady/rate3e-4|--set shear.protocol=steady --set shear.rate=3e-4 --set shear.strain=2 --set shear.transient_strain=0.5"
  "relaxation|--set shear.protocol=relaxation --set shear.gamma0=0.01 --set shear.ramp_time=10 --set shear.duration=2000"
  "steady/rate1e-3|--set shear.protocol=steady --set shear.rate=1e-3 --set shear.strain=2 --set shear.transient_strain=0.5"
  "amplitude-sweep|--set shear.protocol=amplitude-sweep --set shear.gamma0_min=1e-3 --set shear.gamma0_max=1 --set shear.points=7 --set shear.omega=0.1 --set shear.cycles=3 --set shear.transient_cycles=1"
  "oscillatory|--set shear.gamma0=1 --set shear.omega=1e-2 --set shear.cycles=2 --set shear.transient_cycles=1"
  "steady/rate3e-3|--set shear.protocol=steady --set shear.rate=3e-3 --set shear.strain=2 --set shear.transient_strain=0.5"
  "rest|--set shear.gamma0=0 --set shear.omega=1e-2 --set shear.cycles=1 --set shear.transient_cycles=0"
  "steady/rate1e-2|--set shear.protocol=steady --set shear.rate=1e-2 --set shear.strain=2 --set shear.transient_strain=0.5"
  "steady/rate3e-2|--set shear.protocol=steady --set shear.rate=3e-2 --set shear.strain=2 --set shear.transient_strain=0.5"
  "steady/rate1e-1|--set shear.protocol=steady --set shear.rate=1e-1 --set shear.strain=2 --set shear.transient_strain=0.5"
)

# Lane k runs the runs k, k + 2, ...
lane() {
  local k=$1
  for ((i = k; i < ${#runs[@]}; i += 2)); do
    local name=${runs[$i]%%|*} settings=${runs[$i]#*|}
    local run_start
    run_start=$(date +%s%N)
    # shellcheck disable=SC2086
    "$bin" run "${common[@]}" $settings --out "$out/$name"
    echo "  $name: $(seconds_since "$run_start") s"
  done
}
lane 0 &
first=$!
lane 1
wait "$first"

"$bin" plot "$out/oscillatory" --out "$out/figures/oscillatory.png"
"$bin" plot "$out"/steady/rate* --out "$out/figures/flow-curve.png"
"$bin" plot "$out/amplitude-sweep" --out "$out/figures/amplitude-sweep.png"
"$bin" plot "$out/frequency-sweep" --out "$out/figures/frequency-sweep.png"
"$bin" plot "$out/relaxation" --out "$out/figures/relaxation.png"
echo "Herschel-Bulkley, n free:"
"$bin" fit --model herschel-bulkley "$out"/steady/rate* --out "$out/fit-herschel-bulkley.json"
echo "Herschel-Bulkley, n = 2/5 (the paper's eq. (14)):"
"$bin" fit --model herschel-bulkley --exponent 0.4 "$out"/steady/rate* \
  --out "$out/fit-herschel-bulkley-0.4.json"
echo "make protocols: $(seconds_since "$start") s in all"
