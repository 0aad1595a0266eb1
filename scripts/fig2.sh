#!/usr/bin/env bash
# The paper's Fig. 2 alone, the benchmark of a whole figure: 3D spheres, N = 4000, phi = 0.67,
# gamma0 = 1, omega = 1e-1, 1e-2, 1e-3, 1e-4, FIG2_MEASURED_CYCLES measured cycles (3) after one
# transient cycle, then the Lissajous figure in $FIG2_DIR/figures (fig2-3d.png and the slow
# panel fig2-3d-slow.png). Prints the wall time of the whole (runs and figure).
#
# Two lanes, one thread each (at N = 4000 one thread per run beats two threads on one run): the
# omega = 1e-4 run, nine tenths of the steps, in one; omega = 1e-3, 1e-2, 1e-1 one after
# another in the other. When the second lane is done, the omega = 1e-4 run is stopped with
# SIGTERM (it writes its checkpoint) and resumed with two threads on the freed core: the output
# is the same for any thread count and exactly continued after a restart (tests/physics), so
# the figure does not depend on when that happens (the run's "stopped by SIGTERM" notice on
# stderr is that handoff). Each run's time is printed as it ends.
#
# Environment: FIG2_DIR (runs/fig2), FIG2_MEASURED_CYCLES (3), GRANRHEO_BIN
# (build/release/src/cli/granrheo).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${GRANRHEO_BIN:-build/release/src/cli/granrheo}
out=${FIG2_DIR:-runs/fig2}
measured=${FIG2_MEASURED_CYCLES:-3}
mkdir -p "$out"
seconds_since() { awk -v now="$(date +%s%N)" -v then="$1" 'BEGIN { printf "%.1f", (now - then) / 1e9 }'; }
start=$(date +%s%N)
shear=(--quiet --set system.dimension=3 --set system.phi=0.67 --set system.n=4000
  --set shear.gamma0=1 --set shear.cycles=$((measured + 1)) --set shear.transient_cycles=1)
"$bin" run "${shear[@]}" --overwrite --threads 1 --out "$out/fig2-3d/omega1e-4" \
  --set shear.omega=1e-4 &
slow=$!
# If the other lane fails, the slow run is not left running on its own.
trap 'kill -TERM "$slow" 2>/dev/null || true' EXIT
for omega in 1e-3 1e-2 1e-1; do
  run_start=$(date +%s%N)
  "$bin" run "${shear[@]}" --overwrite --threads 1 --out "$out/fig2-3d/omega$omega" \
    --set shear.omega="$omega"
  echo "  omega = $omega: $(seconds_since "$run_start") s"
done
# The slow run exits with 143 when SIGTERM stops it (after writing its checkpoint), 0 if it had
# already finished.
kill -TERM "$slow" 2>/dev/null || true
slow_status=0
wait "$slow" || slow_status=$?
trap - EXIT
if [[ $slow_status -eq 143 && -f $out/fig2-3d/omega1e-4/checkpoint.bin ]]; then
  echo "  omega = 1e-4: stopped after $(seconds_since "$start") s on one thread, resumed on two"
  "$bin" run --quiet --resume "$out/fig2-3d/omega1e-4" --threads 2
elif [[ $slow_status -ne 0 ]]; then
  echo "fig2: the omega = 1e-4 run failed (exit status $slow_status)" >&2
  exit "$slow_status"
fi
echo "  omega = 1e-4: $(seconds_since "$start") s"
/usr/bin/python3 scripts/paper_figures.py "$out" > /dev/null
echo "granrheo fig2: $(seconds_since "$start") s in all; figures in $out/figures"
