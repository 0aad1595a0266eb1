# shellcheck shell=bash
# Shared by the engine tests (sourced): the small sweep they all run and the comparison of a
# sweep directory's tables with those of the local pool.

# small_sweep FILE: the small sweep (small-sweep.toml beside this script), copied to FILE.
small_sweep() {
  cp "$(dirname "${BASH_SOURCE[0]}")/small-sweep.toml" "$1"
}

# sweep_csv_without_timings FILE: sweep.csv less its steps_per_s and wall_time_s columns, the
# only ones that differ between two runs of the same sweep. Found by name: the result columns
# in between depend on the protocol. Python's csv module, since a failure reason may hold
# commas inside quotes.
sweep_csv_without_timings() {
  python3 - "$1" <<'PY'
import csv, sys
with open(sys.argv[1], newline="") as f:
    rows = list(csv.reader(f))
header = rows[0]
missing = [c for c in ("steps_per_s", "wall_time_s") if c not in header]
if missing:
    sys.exit(f"{sys.argv[1]}: no column {', '.join(missing)} in {header}")
keep = [i for i, c in enumerate(header) if c not in ("steps_per_s", "wall_time_s")]
out = csv.writer(sys.stdout, lineterminator="\n")
for row in rows:
    out.writerow([row[i] for i in keep])
PY
}

# all_points_done DIR N: sweep.csv has N rows, every one with status done.
all_points_done() {
  python3 - "$1/sweep.csv" "$2" <<'PY'
import csv, sys
with open(sys.argv[1], newline="") as f:
    rows = list(csv.DictReader(f))
bad = [f"{r['index']} {r['name']}: {r['status']} {r['reason']}" for r in rows if r["status"] != "done"]
if len(rows) != int(sys.argv[2]) or bad:
    sys.exit(f"{sys.argv[1]}: {len(rows)} rows, expected {sys.argv[2]}; not done: {bad}")
PY
}

# same_tables REF GOT: every point of GOT done, its sweep.csv equal to REF's but for the
# timings, its summary.csv byte-identical. Prints the difference on failure.
same_tables() {
  local ref=$1 got=$2 n
  n=$(($(wc -l <"$ref/sweep.csv") - 1))
  all_points_done "$ref" "$n"
  all_points_done "$got" "$n"
  if ! diff <(sweep_csv_without_timings "$ref/sweep.csv") \
            <(sweep_csv_without_timings "$got/sweep.csv"); then
    echo "sweep.csv of $got differs from the local pool's ($ref)" >&2
    return 1
  fi
  if ! cmp "$ref/summary.csv" "$got/summary.csv"; then
    diff "$ref/summary.csv" "$got/summary.csv" >&2 || true
    echo "summary.csv of $got differs from the local pool's ($ref)" >&2
    return 1
  fi
}
