#!/usr/bin/python3
"""The frictional jamming table and figure of docs/friction.md from scripts/friction_jamming.sh.

Usage: friction_jamming.py RUNS_DIR [FIGURE.png]   (figure: docs/figures/friction-jamming.png)

For each compression rate and mu (RUNS_DIR/rate-R/mu-M/seed-S/summary.json of `granrheo
compress`) prints, as Markdown, the jammed packings' phi at the final (target) pressure, Z of
all grains, Z of the non-rattlers, the fraction of rattlers and of sliding contacts (rattlers as a count), each as the
mean and standard error over the packings, and the time the compressions took. The figure
draws phi_J and Z against mu, with the limits Silbert (Soft Matter 6, 2918, 2010) reports for
monodisperse spheres: phi_J from random close packing (about 0.64) at mu -> 0 to random loose
packing (about 0.55) at large mu, and Z at jamming from 6 to 4.
"""
import json
import math
import sys
from pathlib import Path


def mean_and_error(values):
    n = len(values)
    mean = sum(values) / n
    if n < 2:
        return mean, math.nan
    variance = sum((v - mean) ** 2 for v in values) / (n - 1)
    return mean, math.sqrt(variance / n)


def fmt(values, digits):
    mean, error = mean_and_error(values)
    return f"{mean:.{digits}f} ± {error:.{digits}f}"


def collect(root):
    """{(rate, mu): [summary, ...]} of every finished compression."""
    groups = {}
    for path in sorted(root.glob("rate-*/mu-*/seed-*/summary.json")):
        with open(path) as handle:
            summary = json.load(handle)
        rate = float(path.parts[-4].removeprefix("rate-"))
        mu = float(path.parts[-3].removeprefix("mu-"))
        groups.setdefault((rate, mu), []).append(summary)
    return groups


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    root = Path(sys.argv[1])
    groups = collect(root)
    if not groups:
        sys.exit(f"friction_jamming.py: no compression under {root}")
    print("| rate dφ/dt | μ | jammed | φ at P_final | P_final (10⁻⁴) | Z | Z_nr | rattlers | "
          "sliding | core-min |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    series = {}
    for (rate, mu), summaries in sorted(groups.items()):
        jammed = [s for s in summaries if s["outcome"] == "jammed"]
        minutes = sum(s["wall_time_s"] + s["preparation"]["wall_time_s"] for s in summaries) / 60
        if not jammed:
            print(f"| {rate:g} | {mu:g} | 0 of {len(summaries)} | | | | | | | {minutes:.1f} |")
            continue
        final = [s["final"] for s in jammed]
        phi = [f["phi"] for f in final]
        z = [f["Z"] for f in final]
        z_nr = [f["Z_nr"] for f in final]
        print(f"| {rate:g} | {mu:g} | {len(jammed)} of {len(summaries)} | {fmt(phi, 4)} | "
              f"{fmt([f['P'] * 1e4 for f in final], 2)} | {fmt(z, 3)} | {fmt(z_nr, 3)} | "
              f"{fmt([f['rattlers'] for f in final], 0)} | "
              f"{fmt([f['sliding'] for f in final], 3)} | {minutes:.1f} |")
        series.setdefault(rate, []).append((mu, phi, z, z_nr))
    if len(sys.argv) == 3:
        draw(series, sys.argv[2])


def draw(series, figure):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    # mu = 0 is drawn at the left edge of the log axis.
    zero_at = 1e-3
    fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.6))
    for rate, points in sorted(series.items()):
        xs = [mu if mu > 0 else zero_at for mu, *_ in points]
        for axis, index, label in ((left, 1, "φ at jamming"), (right, 3, "Z_nr"), (right, 2, "Z")):
            means, errors = zip(*(mean_and_error(p[index]) for p in points))
            axis.errorbar(xs, means, yerr=errors, marker="o", capsize=3,
                          label=f"{label}, dφ/dt = {rate:g}")
    left.axhline(0.64, color="gray", ls=":", label="≈0.64 (μ → 0, Silbert 2010)")
    left.axhline(0.55, color="gray", ls="--", label="≈0.55 (large μ, Silbert 2010)")
    right.axhline(6, color="gray", ls=":", label="6 (isostatic, μ = 0)")
    right.axhline(4, color="gray", ls="--", label="4 (isostatic, μ → ∞)")
    for axis in (left, right):
        axis.set_xscale("log")
        axis.set_xlabel("μ  (μ = 0 drawn at 10⁻³)")
        axis.legend(fontsize=7)
    left.set_ylabel("φ_J")
    right.set_ylabel("contact number")
    fig.suptitle("3D mixture, N = 1000, compression to P = 1e-4: mean ± s.e. over packings",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(figure, dpi=120)


if __name__ == "__main__":
    main()
