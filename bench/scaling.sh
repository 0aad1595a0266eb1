#!/usr/bin/env bash
# Whole-run throughput and memory against system size, thread scaling and ensemble throughput.
#
#   bench/scaling.sh                                   # the full table
#   SIZES="1000 4000 16000" DIMENSIONS=3 bench/scaling.sh
#
# 1. bench_scaling (bench/bench_scaling.cpp), one process per row so that the peak RSS is that
#    row's: N = SIZES in DIMENSIONS (3D phi = 0.67, 2D phi = 0.87), one thread, and again with
#    two threads for N >= THREADED_FROM. Every row shears the same window, WINDOW_STEPS steps
#    from t = 0, so that every N does the same work per grain (the rebuild rate depends on how
#    far into the cycle a run gets); small N shear it several times (--repeats, the timings
#    summed) until about PARTICLE_STEPS_<D>D particle-steps are done (N = 1e6 takes one
#    window; run times: docs/performance.md). N above MAX_CELL grains are tiled
#    copies of a FIRE-relaxed packing (bench/tiled_packing.hpp).
# 2. The ensemble check: `granrheo run` of ENSEMBLE_N grains in 3D for ENSEMBLE_STEPS steps with
#    ensemble.samples = 1 on one thread, then samples = 2 on two threads (one sample per
#    thread); throughput = particle-steps/s of all samples (summary.json).
# Prints the table (particle-steps/s, the ratio to the one-thread N = 4000 figure of the same
# dimension, bytes per grain: peak RSS / N and the RSS growth during the run / N), the thread
# speed-ups and the ensemble ratio; every bench_scaling JSON line goes to OUT/scaling.jsonl, and
# the summary lines (prefixed "json: ") to the end of the output.
#
# The window holds the first neighbor rebuilds of the shear, fewer than a whole cycle's average
# (about 55 per 1000 steps at N = 4000): the table shows the builds per 1000 steps of each row,
# and the long-run figure at N = 4000 is bench/compare-lammps.sh's (5000 steps).
#
# Environment: BUILD_DIR (default build/release), OUT (default runs/scaling), SIZES, DIMENSIONS,
# WINDOW_STEPS (default 300), PARTICLE_STEPS_3D (2.4e7), PARTICLE_STEPS_2D (3.2e7),
# MAX_CELL (4000), THREADED_FROM (64000), ENSEMBLE_N (4000),
# ENSEMBLE_STEPS (3000; 0 skips the ensemble check). OpenMP's wait policy is left as it is (as
# `granrheo run` gets it): OMP_WAIT_POLICY=passive puts a thread to sleep at every barrier, and
# a step has about seven (64,000 grains, two threads: 1.64x one thread passive, 1.92x default).
set -euo pipefail

cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build/release}
OUT=${OUT:-runs/scaling}
SIZES=${SIZES:-"1000 4000 16000 64000 256000 1000000"}
DIMENSIONS=${DIMENSIONS:-"3 2"}
PARTICLE_STEPS_3D=${PARTICLE_STEPS_3D:-2.4e7}
PARTICLE_STEPS_2D=${PARTICLE_STEPS_2D:-3.2e7}
WINDOW_STEPS=${WINDOW_STEPS:-300}
MAX_CELL=${MAX_CELL:-4000}
THREADED_FROM=${THREADED_FROM:-64000}
ENSEMBLE_N=${ENSEMBLE_N:-4000}
ENSEMBLE_STEPS=${ENSEMBLE_STEPS:-3000}
BENCH=$BUILD_DIR/bench/bench_scaling
GRANRHEO=$BUILD_DIR/src/cli/granrheo

for binary in "$BENCH" "$GRANRHEO"; do
  [[ -x $binary ]] || { echo "scaling: $binary not found: build first (or set BUILD_DIR)" >&2; exit 2; }
done
command -v jq >/dev/null || { echo "scaling: jq is needed" >&2; exit 2; }
mkdir -p "$OUT"
JSONL=$OUT/scaling.jsonl
: >"$JSONL"

repeats_for() {  # $1 = dimension, $2 = N
  local target=$PARTICLE_STEPS_3D
  [[ $1 -eq 2 ]] && target=$PARTICLE_STEPS_2D
  awk -v t="$target" -v n="$2" -v s="$WINDOW_STEPS" \
    'BEGIN { r = int(t / (n * s) + 0.5); print r < 1 ? 1 : r }'
}

echo "scaling: $(date -u +%Y-%m-%dT%H:%MZ), $(getconf _NPROCESSORS_ONLN) cores," \
  "load $(cut -d' ' -f1-3 /proc/loadavg), $BENCH"
for dimension in $DIMENSIONS; do
  for n in $SIZES; do
    thread_counts=1
    if [[ $n -ge $THREADED_FROM ]]; then thread_counts="1 2"; fi
    for threads in $thread_counts; do
      OMP_NUM_THREADS=$threads "$BENCH" --dimension "$dimension" --n "$n" \
        --steps "$WINDOW_STEPS" --repeats "$(repeats_for "$dimension" "$n")" \
        --threads "$threads" --max-cell "$MAX_CELL" \
        >>"$JSONL"
      tail -n 1 "$JSONL" | jq -r '"  \(.dimension)D N = \(.n), \(.threads) thread(s): \(.repeats) x \(.steps) steps in \(.wall_s * 100 | round / 100) s"' >&2
    done
  done
done

echo
echo "every row: $WINDOW_STEPS steps from t = 0 (gamma0 = 1, omega = 1e-2), 'runs' times"
printf '%-3s %9s %7s %6s %8s %12s %9s %9s %11s %9s\n' dim N threads runs wall_s \
  particle-st/s 'vs 4000' bytes/gr run_B/gr rebuild/1k
jq -r -s '
  (map(select(.n == 4000 and .threads == 1)) | map({key: (.dimension | tostring),
    value: .particle_steps_per_s}) | from_entries) as $reference
  | .[] | [.dimension, .n, .threads, .repeats, (.wall_s * 100 | round / 100),
           (.particle_steps_per_s | round),
           (if $reference[.dimension | tostring] then
              (.particle_steps_per_s / $reference[.dimension | tostring] * 100 | round / 100)
            else "-" end),
           (.bytes_per_grain | round), (.run_rss_growth_bytes_per_grain | round),
           (.neighbor_rebuilds_per_1000_steps * 10 | round / 10)] | @tsv' "$JSONL" |
  awk -F'\t' '{ printf "%-3s %9s %7s %6s %8s %12s %9s %9s %11s %9s\n", $1, $2, $3, $4, $5, $6, $7, $8, $9, $10 }'

echo
SUMMARY=()
while IFS= read -r line; do
  echo "two threads: $line"
  SUMMARY+=("$line")
done < <(jq -c -s '
  group_by([.dimension, .n]) | .[] | select(length == 2)
  | (map(select(.threads == 1))[0]) as $one | (map(select(.threads == 2))[0]) as $two
  | {check: "threads", dimension: $one.dimension, n: $one.n,
     particle_steps_per_s_1_thread: ($one.particle_steps_per_s | round),
     particle_steps_per_s_2_threads: ($two.particle_steps_per_s | round),
     speedup: ($two.particle_steps_per_s / $one.particle_steps_per_s * 1000 | round / 1000)}' \
  "$JSONL")

if [[ $ENSEMBLE_STEPS -gt 0 ]]; then
  cycles=$(awk -v s="$ENSEMBLE_STEPS" 'BEGIN { printf "%.17g", (s - 0.5) * 0.2 * 0.01 / (2 * atan2(0, -1)) }')
  for samples in 1 2; do
    rm -rf "$OUT/ensemble-$samples"
    OMP_NUM_THREADS=$samples "$GRANRHEO" run --set system.n="$ENSEMBLE_N" \
      --set shear.cycles="$cycles" --set shear.transient_cycles=0 \
      --set ensemble.samples="$samples" --threads "$samples" --quiet --out "$OUT/ensemble-$samples"
  done
  line=$(jq -c -n --slurpfile one "$OUT/ensemble-1/summary.json" \
    --slurpfile two "$OUT/ensemble-2/summary.json" '
    {check: "ensemble", dimension: 3, n: $one[0].n, steps: $one[0].steps,
     particle_steps_per_s_1_sample_1_thread: ($one[0].particle_steps_per_s | round),
     particle_steps_per_s_2_samples_2_threads: ($two[0].particle_steps_per_s | round),
     ratio: ($two[0].particle_steps_per_s / $one[0].particle_steps_per_s * 1000 | round / 1000)}')
  echo "ensemble: $line"
  SUMMARY+=("$line")
fi
for line in "${SUMMARY[@]}"; do echo "json: $line"; done
