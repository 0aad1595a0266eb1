#!/usr/bin/env bash
# Jamming of frictional spheres against mu (docs/friction.md): `granrheo compress` of the
# paper's 3D mixture from phi = 0.5 up to P = 1e-4 with linear-friction (kt = 2/7, eta_t = 1/2)
# at each mu, the frictionless law at mu = 0, FJ_SEEDS packings each; then
# scripts/friction_jamming.py writes the table and docs/figures/friction-jamming.png.
# A finished compression (its summary.json) is kept, so the script resumes where it stopped.
#
# Environment: FJ_DIR (runs/friction-jamming), FJ_N (1000), FJ_SEEDS (4), FJ_MUS
# ("0 0.01 0.1 0.3 1 10"), FJ_RATES (d phi / dt, "1e-4"), JOBS (compressions at once, nproc),
# GRANRHEO_BIN (build/release/src/cli/granrheo).
set -euo pipefail
cd "$(dirname "$0")/.."
export bin=${GRANRHEO_BIN:-build/release/src/cli/granrheo}
out=${FJ_DIR:-runs/friction-jamming}
export n=${FJ_N:-1000}
seeds=${FJ_SEEDS:-4}
mus=${FJ_MUS:-0 0.01 0.1 0.3 1 10}
rates=${FJ_RATES:-1e-4}
jobs=${JOBS:-$(nproc)}
start=$(date +%s)
mkdir -p "$out"
# One compression: rate, mu, seed, directory.
compress_one() {
  local rate=$1 mu=$2 seed=$3 dir=$4
  if [[ -f $dir/summary.json ]] && ! grep -q '"outcome": "interrupted"' "$dir/summary.json"; then
    return 0
  fi
  local law=(--set contact.law=linear-friction --set contact.mu="$mu")
  [[ $mu == 0 ]] && law=(--set contact.law=linear)
  "$bin" compress --quiet --overwrite --threads 1 --out "$dir" --rate "$rate" \
    --set system.dimension=3 --set system.n="$n" --set system.seed="$seed" "${law[@]}" \
    || echo "  $dir: exit $?" >&2
  echo "  $dir: $(python3 -c "import json,sys; s=json.load(open(sys.argv[1])); \
print(s['outcome'], round(s['wall_time_s'], 1), 's')" "$dir/summary.json")"
}
export -f compress_one
for rate in $rates; do
  for mu in $mus; do
    for seed in $(seq 1 "$seeds"); do
      echo "$rate $mu $seed $out/rate-$rate/mu-$mu/seed-$seed"
    done
  done
done | xargs -P "$jobs" -L 1 bash -c 'compress_one "$@"' _
/usr/bin/python3 scripts/friction_jamming.py "$out"
echo "friction jamming: $(( $(date +%s) - start )) s"
