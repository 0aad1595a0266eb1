#!/usr/bin/python3
"""Reading a collected granrheo sweep: its points, their results, and means over the packings.

A module for the scripts that draw or fit a sweep (scripts/paper_figures.py), and a command for
shell scripts (scripts/paper.sh):

  /usr/bin/python3 scripts/sweep_table.py DIR --seeds
      the seeds of the points that are done, one a line
  /usr/bin/python3 scripts/sweep_table.py DIR [--seed K] [--max KEY=VALUE]...
      the directories of the points that are done (with that seed, with KEY <= VALUE), one a line

DIR/sweep.csv (written by `granrheo collect`, and at the end of every sweep) gives each point's
status and results; a point's own files are DIR/points/NAME (docs/sweeps.md). The directory is
built from DIR rather than read from points.csv, so that a finished sweep read from another
place (copied, mounted elsewhere) still finds its points.
"""

import argparse
import csv
import json
import math
import pathlib
import sys
import tomllib


def fail(message):
    print(f"sweep_table.py: error: {message}", file=sys.stderr)
    sys.exit(2)


def number(text):
    """A sweep.csv cell as a float; an empty cell (a result the point does not have) is NaN."""
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def read_points(sweep_dir):
    """sweep.csv's rows, each with "dir", the point's directory (a pathlib.Path)."""
    root = pathlib.Path(sweep_dir)
    try:
        with open(root / "sweep.csv", newline="") as handle:
            rows = list(csv.DictReader(handle))
    except OSError as error:
        fail(f"{root}: no sweep.csv ({error.strerror}); run `granrheo collect {root}`")
    for row in rows:
        row["dir"] = root / "points" / row["name"]
    return rows


def base_config(sweep_dir):
    """The resolved configuration every point of the sweep starts from (sweep.json's
    base_config), as a dict."""
    root = pathlib.Path(sweep_dir)
    try:
        return tomllib.loads(json.loads((root / "sweep.json").read_text())["base_config"])
    except (OSError, ValueError, KeyError, TypeError) as error:
        fail(f"{root}: not a collected sweep ({error})")


def dimension(sweep_dir):
    return int(base_config(sweep_dir)["system"]["dimension"])


def finite_or_none(value):
    """For JSON: NaN and infinities, which strict JSON has no word for, become null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {key: finite_or_none(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_none(item) for item in value]
    return value


def done_points(sweep_dir):
    return [row for row in read_points(sweep_dir) if row["status"] == "done"]


def by_value(rows, key):
    """{value of column `key` (a float): its rows}, in increasing order of the value."""
    groups = {}
    for row in rows:
        groups.setdefault(number(row[key]), []).append(row)
    return dict(sorted(groups.items()))


def mean_sem(values):
    """(mean, standard error of the mean, count) of the finite values: the sample standard
    deviation over sqrt(n), NaN for fewer than two values."""
    finite = [v for v in values if math.isfinite(v)]
    n = len(finite)
    if n == 0:
        return math.nan, math.nan, 0
    mean = sum(finite) / n
    if n < 2:
        return mean, math.nan, n
    variance = sum((v - mean) ** 2 for v in finite) / (n - 1)
    return mean, math.sqrt(variance / n), n


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("dir", help="sweep directory")
    parser.add_argument("--seeds", action="store_true", help="print the seeds of the done points")
    parser.add_argument("--seed", help="only the points with this seed")
    parser.add_argument("--max", action="append", default=[], metavar="KEY=VALUE",
                        help="only the points with KEY <= VALUE (an axis key, e.g. shear.omega)")
    args = parser.parse_args()
    rows = done_points(args.dir)
    if args.seeds:
        for seed in sorted({int(row["seed"]) for row in rows}):
            print(seed)
        return
    if args.seed is not None:
        rows = [row for row in rows if row["seed"] == args.seed]
    for condition in args.max:
        key, _, value = condition.partition("=")
        if rows and key not in rows[0]:
            fail(f"{args.dir}/sweep.csv has no column {key}")
        rows = [row for row in rows if number(row[key]) <= float(value)]
    for row in rows:
        print(row["dir"])


if __name__ == "__main__":
    main()
