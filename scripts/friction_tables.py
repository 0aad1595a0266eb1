#!/usr/bin/python3
"""The tables and the figure of docs/friction.md from scripts/friction.sh's runs.

Usage: friction_tables.py RUNS_DIR [FIGURE.png]

Prints, as Markdown:
  - the time-step series: the plateau stress (largest S of the measured cycle), G', G'', the
    energy dissipated per cycle and the mean sliding fraction of each dt and number of
    corrections, with the deviation of the plateau from the smallest dt's;
  - the Fig. 2 protocol at mu = 0, 0.1 and 1: the same readings per omega.
With FIGURE.png, draws the Lissajous loops of the Fig. 2 runs, one panel per omega.
"""
import csv
import json
import math
import sys
from pathlib import Path


def summary(run_dir):
    with open(run_dir / "summary.json") as handle:
        return json.load(handle)


def mean_sliding(run_dir):
    """The mean of the `sliding` column over the measured (non-transient) rows; NaN without it."""
    with open(run_dir / "timeseries.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    values = [float(r["sliding"]) for r in rows if "sliding" in r and r["transient"] == "0"]
    return sum(values) / len(values) if values else math.nan


def readings(run_dir):
    s = summary(run_dir)
    ensemble = s["analysis"]["ensemble"]
    # The check before the first step (the rechecks during the run are shorter).
    stability = s.get("stability", {})
    if isinstance(stability, list):
        stability = stability[0] if stability else {}
    return {
        "plateau": s["S_max_last_cycle"],
        "G_storage": ensemble["G_storage"],
        "G_loss": ensemble["G_loss"],
        "energy": ensemble["energy_per_cycle"],
        "sliding": mean_sliding(run_dir),
        "growth": stability.get("frictional_growth_per_step", math.nan),
        "wall": s["wall_time_s"],
        "steps": s["steps"],
    }


def fmt(value, digits=4):
    if isinstance(value, float) and math.isnan(value):
        return "—"
    return f"{value:.{digits}g}"


def dt_table(root):
    runs = sorted((root / "dt").glob("dt*-c*"), key=lambda p: (-float(p.name[2:].split("-c")[0]),
                                                                 int(p.name.split("-c")[1])))
    runs = [r for r in runs if (r / "summary.json").exists()]
    if not runs:
        return
    finest = min(runs, key=lambda p: float(p.name[2:].split("-c")[0]))
    reference = readings(finest)["plateau"]
    print("| dt | corrections | plateau S | vs finest | G' | G'' | energy per cycle "
          "| sliding fraction | linearised growth per step | steps | wall (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for run in runs:
        dt, corrections = run.name[2:].split("-c")
        r = readings(run)
        deviation = 100.0 * (r["plateau"] / reference - 1.0)
        print(f"| {dt} | {corrections} | {fmt(r['plateau'])} | {deviation:+.1f}% "
              f"| {fmt(r['G_storage'])} | {fmt(r['G_loss'])} | {fmt(r['energy'])} "
              f"| {fmt(r['sliding'], 3)} | {fmt(r['growth'], 5)} | {r['steps']} "
              f"| {r['wall']:.0f} |")
    print()


def fig2_runs(root):
    runs = {}
    for mu_dir in sorted((root / "fig2").glob("mu*")):
        for omega_dir in sorted(mu_dir.glob("omega*")):
            if (omega_dir / "summary.json").exists():
                runs[(mu_dir.name[2:], omega_dir.name[5:])] = omega_dir
    return runs


def fig2_table(root):
    runs = fig2_runs(root)
    if not runs:
        return
    print("| mu | omega | plateau S | G' | G'' | G''/omega | energy per cycle | sliding fraction "
          "| wall (s) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for (mu, omega), run in sorted(runs.items(), key=lambda kv: (float(kv[0][0]),
                                                                 -float(kv[0][1]))):
        r = readings(run)
        print(f"| {mu} | {omega} | {fmt(r['plateau'])} | {fmt(r['G_storage'])} "
              f"| {fmt(r['G_loss'])} | {fmt(r['G_loss'] / float(omega))} | {fmt(r['energy'])} "
              f"| {fmt(r['sliding'], 3)} | {r['wall']:.0f} |")
    print()


def read_lissajous(run_dir):
    gamma, stress = [], []
    with open(run_dir / "lissajous.csv", newline="") as handle:
        for row in csv.DictReader(handle):
            gamma.append(float(row["gamma"]) if row["gamma"] else math.nan)
            stress.append(float(row["S"]) if row["S"] else math.nan)
    return gamma, stress


def figure(root, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = fig2_runs(root)
    omegas = sorted({omega for _, omega in runs}, key=float, reverse=True)
    if not omegas:
        return
    fig, axes = plt.subplots(1, len(omegas), figsize=(4.2 * len(omegas), 3.6), squeeze=False)
    for axis, omega in zip(axes[0], omegas):
        for (mu, o), run in sorted(runs.items(), key=lambda kv: float(kv[0][0])):
            if o != omega:
                continue
            gamma, stress = read_lissajous(run)
            label = "frictionless" if float(mu) == 0.0 else f"$\\mu$ = {mu}"
            axis.plot(gamma + gamma[:1], stress + stress[:1], label=label)
        axis.set_title(f"$\\omega$ = {omega}")
        axis.set_xlabel("$\\gamma$")
        axis.set_ylabel("$S$")
        axis.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    root = Path(sys.argv[1])
    dt_table(root)
    fig2_table(root)
    if len(sys.argv) == 3:
        figure(root, sys.argv[2])


if __name__ == "__main__":
    main()
