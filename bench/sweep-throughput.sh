#!/usr/bin/env bash
# Points per hour of a sweep: one local job, two local jobs, and two MPI ranks (when granrheo
# was built with MPI), on the same sweep in fresh directories, one after the other.
#
#   bench/sweep-throughput.sh              # N=2000 CYCLES=30: 8 points of 9425 steps
#   N=4000 CYCLES=4 bench/sweep-throughput.sh
#
# The sweep: 4 amplitudes x 2 packings (seeds 1, 2) of N grains at phi = 0.67, CYCLES cycles at
# omega = 0.1, every point its own process. Points of one seed share one prepared packing, so
# FIRE runs twice per sweep, not 8 times: the script counts the packing files. Prints the wall
# time of each way, points per hour, the ratios to one job, and a JSON line ("json: ").
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${BUILD_DIR:-build/release}/src/cli/granrheo
N=${N:-2000}
CYCLES=${CYCLES:-30}
WORK=${WORK:-$(mktemp -d /tmp/granrheo-sweep-bench.XXXXXX)}
mkdir -p "$WORK"
SWEEP="$WORK/sweep.toml"
cat > "$SWEEP" <<TOML
[set]
"system.n" = $N
"shear.omega" = 0.1
"shear.cycles" = $CYCLES
"shear.transient_cycles" = 1.0
[sweep]
"shear.gamma0" = { log = [1e-3, 1.0, 4] }
samples = 2
TOML
POINTS=$("$BIN" sweep "$SWEEP" --list --out "$WORK/list" | tail -n +2 | wc -l)

measure() {  # name, command...: wall seconds of the command
  local name=$1
  shift
  rm -rf "${WORK:?}/$name"
  local start end
  start=$(date +%s.%N)
  if ! "$@" > "$WORK/$name.log" 2>&1; then
    tail -n 3 "$WORK/$name.log" >&2
    echo "sweep-throughput.sh: $name failed (log: $WORK/$name.log)" >&2
    exit 1
  fi
  end=$(date +%s.%N)
  awk "BEGIN { print $end - $start }"
}

one=$(measure jobs1 "$BIN" sweep "$SWEEP" --out "$WORK/jobs1" --jobs 1)
two=$(measure jobs2 "$BIN" sweep "$SWEEP" --out "$WORK/jobs2" --jobs 2)
packings=$(find "$WORK/jobs2/packings" -name '*.packing' | wc -l)
mpi=""
if ldd "$BIN" | grep -q libmpi && command -v mpirun > /dev/null; then
  root=""
  [ "$(id -u)" -eq 0 ] && root="--allow-run-as-root"
  mpi=$(measure mpi2 mpirun $root --oversubscribe -np 2 "$BIN" sweep "$SWEEP" --out "$WORK/mpi2")
fi
per_hour() { awk "BEGIN { print $POINTS * 3600 / $1 }"; }
ratio() { awk "BEGIN { print $1 / $2 }"; }
printf "%d points of N = %d, %s cycles at omega = 0.1; %d packings prepared for them\n" \
  "$POINTS" "$N" "$CYCLES" "$packings"
printf "1 job       %7.1f s  %7.0f points/h\n" "$one" "$(per_hour "$one")"
printf "2 jobs      %7.1f s  %7.0f points/h  x%.2f\n" "$two" "$(per_hour "$two")" \
  "$(ratio "$one" "$two")"
if [ -n "$mpi" ]; then
  printf "2 MPI ranks %7.1f s  %7.0f points/h  x%.2f\n" "$mpi" "$(per_hour "$mpi")" \
    "$(ratio "$one" "$mpi")"
fi
echo "json: {\"points\": $POINTS, \"n\": $N, \"packings\": $packings, \"one_job_s\": $one," \
  "\"two_jobs_s\": $two, \"mpi_two_ranks_s\": ${mpi:-null}}"
