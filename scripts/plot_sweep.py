#!/usr/bin/python3
"""Figures of a granrheo sweep: each result against each swept axis.

Reads DIR/sweep.json (the axes, and whether each is log-spaced) and DIR/summary.csv (the mean
and standard error over the samples of each combination of axis values, written by `granrheo
collect`). For each axis it draws one figure, OUT-<axis>.png (OUT.png when the sweep has one
axis), with one panel per result (G', G'', tan delta, S_max, S_mean, P_mean, ...), the result's
mean against the axis's values, one curve per combination of the other axes' values, error bars
from the samples' standard error. Log axes where the axis is log-spaced, and for a result whose
values are all positive and span more than a decade. Writes PNG and PDF.

Usually run through `granrheo plot DIR`; exit code 2 means bad input (one line on stderr).
"""

import argparse
import csv
import json
import math
import pathlib
import sys

# What a result column is called on the figure (summary.csv's names otherwise).
NAMES = {
    "G_storage": "$G'$", "G_loss": "$G''$", "tan_delta": r"$\tan\delta$",
    "I3_I1": "$I_3/I_1$", "plastic_ratio": "plastic ratio", "S_max": r"$S_\max$",
    "S_min": r"$S_\min$", "energy_per_cycle": "energy per cycle", "S_mean": r"$\langle S\rangle$",
    "P_mean": r"$\langle P\rangle$", "Z_mean": r"$\langle Z\rangle$",
    "G_end_ramp": r"$G$ (end of ramp)", "S_residual": r"$S_\infty$", "t_half": r"$t_{1/2}$",
}
AXIS_NAMES = {"shear.gamma0": r"$\gamma_0$", "shear.omega": r"$\omega$", "shear.rate":
              r"$\dot\gamma$", "system.phi": r"$\phi$", "system.n": "$N$"}


def fail(message, code=2):
    print(f"plot_sweep.py: error: {message}", file=sys.stderr)
    sys.exit(code)


def number(text):
    try:
        value = float(text)
    except ValueError:
        return math.nan
    return value


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dir", metavar="DIR", help="granrheo sweep directory")
    parser.add_argument("--out", default=None, help="PNG file (default DIR/sweep.png)")
    parser.add_argument("--title", default=None, help="figure title")
    parser.add_argument("--quiet", action="store_true", help="do not print the written paths")
    args = parser.parse_args(argv)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    root = pathlib.Path(args.dir)
    try:
        description = json.loads((root / "sweep.json").read_text())
        with open(root / "summary.csv", newline="") as handle:
            rows = list(csv.DictReader(handle))
    except (OSError, ValueError) as error:
        fail(f"{root}: not a collected sweep ({error})")
    axes = description["axes"]
    if not axes:
        fail(f"{root}: the sweep has no axes, only samples: nothing to draw against")
    results = [c for c in (rows[0].keys() if rows else [])
               if c not in ("combination", "samples", "done", "failed")
               and not c.endswith("_sem") and c not in [a["key"] for a in axes]]
    results = [c for c in results if any(math.isfinite(number(r[c])) for r in rows)]
    if not results:
        fail(f"{root}: no point is done yet: no results to draw")

    out = pathlib.Path(args.out) if args.out else root / "sweep.png"
    written = []
    for axis in axes:
        key = axis["key"]
        others = [a["key"] for a in axes if a["key"] != key]
        curves = {}
        for row in rows:
            label = ", ".join(f"{AXIS_NAMES.get(o, o)} = {row[o]}" for o in others)
            curves.setdefault(label, []).append(row)
        columns = min(3, len(results))
        lines = math.ceil(len(results) / columns)
        figure, panels = plt.subplots(lines, columns, figsize=(4.2 * columns, 3.2 * lines),
                                      squeeze=False, constrained_layout=True)
        for panel, result in zip(panels.flat, results):
            every = []
            for label, members in curves.items():
                members = sorted(members, key=lambda r: number(r[key]))
                x = [number(r[key]) for r in members]
                y = [number(r[result]) for r in members]
                e = [number(r[result + "_sem"]) for r in members]
                e = [v if math.isfinite(v) else 0.0 for v in e]
                if not any(math.isfinite(v) for v in y):
                    continue  # every point of this curve failed or has no such result
                every += [v for v in y if math.isfinite(v)]
                panel.errorbar(x, y, yerr=e, marker="o", markersize=3, capsize=2,
                               label=label or None)
            if axis["spacing"] == "log":
                panel.set_xscale("log")
            positive = [v for v in every if v > 0]
            if every and len(positive) == len(every) and max(every) > 10 * min(every):
                panel.set_yscale("log")
            panel.set_xlabel(AXIS_NAMES.get(key, key))
            panel.set_ylabel(NAMES.get(result, result))
            if len(curves) > 1 and panel is panels.flat[0]:
                panel.legend(fontsize="small")
        for panel in list(panels.flat)[len(results):]:
            panel.set_visible(False)
        samples = description.get("samples", 1)
        figure.suptitle(args.title or f"{root.name}: mean of {samples} sample"
                        f"{'s' if samples > 1 else ''} per point, error bars: standard error")
        target = out if len(axes) == 1 else out.with_name(f"{out.stem}-{axis['name']}.png")
        figure.savefig(target, dpi=120)
        figure.savefig(target.with_suffix(".pdf"))
        plt.close(figure)
        written.append(target)
    if not args.quiet:
        for path in written:
            print(path)


if __name__ == "__main__":
    main()
