#!/usr/bin/python3
"""Figures and tables of the paper from the sweeps of scripts/paper.sh, styled like the paper's
panels.

Usage: /usr/bin/python3 scripts/paper_figures.py RUNS_DIR

Reads the sweeps RUNS_DIR/fig{1,2}-{3,2}d (DEM, one point per frequency and packing; read with
scripts/sweep_table.py), RUNS_DIR/fig3/omega*/ (the paper's model, one run per frequency) and
the per-packing fits RUNS_DIR/fit-<model>-<dim>d/seed*.json. Writes to RUNS_DIR/figures:

- fig{1,2}-{3,2}d.png and .pdf (and fig2-*-slow, omega <= 1e-3 alone): for each frequency the
  mean over the packings of the phase-binned Lissajous curve (each point's lissajous.csv, the
  mean over its measured cycles) with a band of one standard error over the packings. Fig. 1
  shows S - S0, each packing's own residual stress S0 (its mean stress over the measured
  cycles) taken off before the mean: a single packing's S0 is larger than its whole response at
  gamma0 = 1e-4, and so is the mean S0 of 8 packings (docs/paper-reproduction.md).
- fig3 and fig3-slow: the model's curves.
- tables.md and tables.json: per dimension and frequency, as mean and standard error over the
  packings, G', G'', tan delta, G''/omega and I3/I1 (Fig. 1, from sweep.csv) and the plateau
  stress of the rising branch (mean S over the measured rows with gamma_dot > 0 and
  0.3 gamma0 < gamma < 1.7 gamma0), the dissipated energy per cycle, the plastic ratio and the
  strain at which the rising branch reaches 90% of its plateau (Fig. 2); the number of
  packings; and each fitted parameter's mean and standard error over the packings' fits.
"""
import csv
import json
import math
import pathlib
import sys

import matplotlib
import numpy as np

import sweep_table

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

plt.rcParams.update({
    "font.family": "serif",
    "mathtext.fontset": "dejavuserif",
    "font.size": 9,
    "axes.linewidth": 0.8,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.top": True,
    "ytick.right": True,
    "legend.frameon": False,
    "savefig.bbox": "tight",
})

SYSTEMS = ((3, 0.67), (2, 0.87))  # dimension, phi: as in studies/paper/*.toml
GAMMA0 = {1: 1e-4, 2: 1.0}
PLATEAU = (0.3, 1.7)     # the window of the rising branch's plateau, in units of gamma0
RISE_FRACTION = 0.9      # the rising branch's strain at this fraction of its plateau
RISE_BINS = 200          # strain bins over [0, 2 gamma0] for the rising branch's mean


def omega_label(omega):
    return r"$\omega = 10^{%d}$" % round(math.log10(omega))


def read_lissajous(run_dir):
    """(gamma, S) of the phase bins of lissajous.csv (NaN where a bin is empty)."""
    with open(run_dir / "lissajous.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    return (np.array([float(r["gamma"]) for r in rows]),
            np.array([float(r["S"]) for r in rows]))


def residual_stress(run_dir):
    """The mean stress S0 over the measured cycles (analysis.csv, ensemble row)."""
    with open(run_dir / "analysis.csv", newline="") as handle:
        for row in csv.DictReader(handle):
            if row["label"] == "ensemble":
                return float(row["S0"])
    return 0.0


def ensemble_curve(points, subtract_residual):
    """The mean over the packings of their phase-binned curves: (gamma, mean S, standard error
    of S, packings). The bins are the same phases in every packing, so they are averaged bin by
    bin; a bin empty in some packing is left out."""
    gammas, stresses = [], []
    for point in points:
        gamma, stress = read_lissajous(point["dir"])
        if subtract_residual:
            stress = stress - residual_stress(point["dir"])
        gammas.append(gamma)
        stresses.append(stress)
    gammas, stresses = np.array(gammas), np.array(stresses)
    keep = np.all(np.isfinite(stresses), axis=0)
    gamma, stress = gammas[:, keep].mean(axis=0), stresses[:, keep]
    count = len(points)
    sem = stress.std(axis=0, ddof=1) / math.sqrt(count) if count > 1 else np.zeros(keep.sum())
    return gamma, stress.mean(axis=0), sem, count


def closed(values):
    return np.append(values, values[:1])


def figure(curves, title, path, gamma0, ylabel):
    """S against gamma, one curve per omega: curves is [(omega, gamma, S, standard error or
    None, packings or None)], drawn with a band of +-1 standard error where there is one."""
    fig, ax = plt.subplots(figsize=(3.4, 2.8))
    for omega, gamma, stress, sem, _ in sorted(curves, key=lambda c: c[0], reverse=True):
        line, = ax.plot(closed(gamma), closed(stress), lw=1.0, label=omega_label(omega))
        if sem is not None and np.any(sem > 0):
            # A band per branch, each monotonic in gamma: one polygon around the whole loop
            # would cancel itself where the loop is narrower than the band.
            turn = int(np.argmax(gamma))
            for branch in (slice(0, turn + 1), slice(turn, None)):
                g, s, e = (closed(v)[branch] for v in (gamma, stress, sem))
                ax.fill_between(g, s - e, s + e, color=line.get_color(), alpha=0.3, lw=0)
    ax.set_xlabel(r"$\gamma$")
    ax.set_ylabel(ylabel)
    ax.set_xlim(0, 2 * gamma0)
    if gamma0 < 1e-2:
        ax.ticklabel_format(axis="both", style="sci", scilimits=(-2, 2))
    ax.axhline(0, color="0.6", lw=0.5)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=4)
    for suffix in (".png", ".pdf"):
        fig.savefig(path.with_suffix(suffix), dpi=200)
    plt.close(fig)
    return path.with_suffix(".png")


def packings_text(curves):
    counts = sorted({c[4] for c in curves})
    text = "/".join(str(c) for c in counts)
    return f"{text} packing{'' if counts == [1] else 's'}"


def rising_branch(run_dir):
    """(gamma, S) of the measured rows of timeseries.csv with gamma_dot > 0."""
    gamma, stress = [], []
    with open(run_dir / "timeseries.csv", newline="") as handle:
        for row in csv.DictReader(handle):
            if row["transient"] == "0" and float(row["gamma_dot"]) > 0:
                gamma.append(float(row["gamma"]))
                stress.append(float(row["S"]))
    return np.array(gamma), np.array(stress)


def plateau_stress(gamma, stress, gamma0):
    window = (gamma > PLATEAU[0] * gamma0) & (gamma < PLATEAU[1] * gamma0)
    return float(stress[window].mean()) if window.any() else math.nan


def rise_strain(gamma, stress, level, gamma0):
    """The strain at which the rising branch, averaged over its cycles in strain bins, first
    reaches `level`, interpolated between the centres of the bins on either side."""
    edges = np.linspace(0.0, 2 * gamma0, RISE_BINS + 1)
    which = np.clip(np.digitize(gamma, edges) - 1, 0, RISE_BINS - 1)
    centres, means = [], []
    for b in range(RISE_BINS):
        if np.any(which == b):
            centres.append(0.5 * (edges[b] + edges[b + 1]))
            means.append(stress[which == b].mean())
    for i, mean in enumerate(means):
        if mean >= level:
            if i == 0:
                return centres[0]
            fraction = (level - means[i - 1]) / (mean - means[i - 1])
            return centres[i - 1] + fraction * (centres[i] - centres[i - 1])
    return math.nan


def fig1_values(point, omega):
    values = {key: sweep_table.number(point[key])
              for key in ("G_storage", "G_loss", "tan_delta", "I3_I1")}
    values["G_loss_over_omega"] = values["G_loss"] / omega
    return values


def fig2_values(point, gamma0):
    gamma, stress = rising_branch(point["dir"])
    plateau = plateau_stress(gamma, stress, gamma0)
    return {"S_plateau": plateau,
            "energy_per_cycle": sweep_table.number(point["energy_per_cycle"]),
            "plastic_ratio": sweep_table.number(point["plastic_ratio"]),
            "gamma_rise": rise_strain(gamma, stress, RISE_FRACTION * plateau, gamma0)}


COLUMNS = {
    1: [("G_storage", "G′"), ("G_loss", "G″"), ("tan_delta", "tan δ"),
        ("G_loss_over_omega", "G″/ω"), ("I3_I1", "I3/I1")],
    2: [("S_plateau", "S plateau"), ("energy_per_cycle", "energy per cycle"),
        ("plastic_ratio", "plastic ratio"), ("gamma_rise", "γ at 90% of plateau")],
}


def table_rows(fig_no, dimension, phi, by_omega):
    """One row per omega: each quantity's mean and standard error over the packings."""
    rows = []
    for omega, points in sorted(by_omega.items(), reverse=True):
        per_packing = [fig1_values(p, omega) if fig_no == 1 else fig2_values(p, GAMMA0[2])
                       for p in points]
        row = {"dimension": dimension, "phi": phi, "gamma0": GAMMA0[fig_no], "omega": omega,
               "packings": len(points)}
        for key, _ in COLUMNS[fig_no]:
            mean, sem, _ = sweep_table.mean_sem([v[key] for v in per_packing])
            row[key] = {"mean": mean, "sem": sem}
        rows.append(row)
    return rows


def with_error(entry):
    mean, sem = entry["mean"], entry["sem"]
    if not math.isfinite(mean):
        return "—"
    return f"{mean:.4g} ± {sem:.2g}" if math.isfinite(sem) else f"{mean:.4g}"


def fit_rows(root):
    """Each per-packing fit's parameters: mean and standard error over the packings."""
    rows = []
    for dimension, _ in SYSTEMS:
        for model in ("kelvin-voigt", "otsuki-hayakawa", "otsuki-hayakawa-low-omega"):
            files = sorted((root / f"fit-{model}-{dimension}d").glob("seed*.json"))
            fits = [json.loads(f.read_text()) for f in files]
            if not fits:
                continue
            row = {"dimension": dimension, "fit": model, "packings": len(fits),
                   "omegas": sorted({r["omega"] for r in fits[0]["runs"]}, reverse=True),
                   "gamma_c_at_search_bound": sum(bool(f.get("gamma_c_at_search_bound"))
                                                  for f in fits),
                   "parameters": {}}
            for p in fits[0]["parameters"]:
                if p.get("fixed"):
                    row["parameters"][p["name"]] = {"mean": p["value"], "sem": math.nan,
                                                    "fixed": True}
                    continue
                values = [next(q["value"] for q in f["parameters"] if q["name"] == p["name"])
                          for f in fits]
                mean, sem, _ = sweep_table.mean_sem(values)
                row["parameters"][p["name"]] = {"mean": mean, "sem": sem}
            mean, sem, _ = sweep_table.mean_sem([f.get("r2", math.nan) for f in fits])
            row["parameters"]["R2"] = {"mean": mean, "sem": sem}
            rows.append(row)
    return rows


def markdown(fig1, fig2, fits):
    lines = ["# Tables", "",
             "Mean ± standard error over the packings (the sample standard deviation over √n);",
             "n is the number of packings.", "",
             "## Fig. 1, γ0 = 1e-4: first-harmonic moduli", ""]
    header = ["", "ω", "n"]
    for rows, fig_no in ((fig1, 1), (fig2, 2)):
        if fig_no == 2:
            lines += ["", "## Fig. 2, γ0 = 1: rising branch (γ̇ > 0, measured cycles)", "",
                      f"Plateau: mean S over {PLATEAU[0]:g} < γ < {PLATEAU[1]:g}; "
                      "γ at 90%: where the packing's rising branch, averaged over its "
                      "measured cycles, first reaches 90% of its plateau.", ""]
        names = [name for _, name in COLUMNS[fig_no]]
        lines.append("| " + " | ".join(header + names) + " |")
        lines.append("|" + "---|" * (len(header) + len(names)))
        for row in rows:
            cells = [f"{row['dimension']}D", f"{row['omega']:g}", str(row["packings"])]
            cells += [with_error(row[key]) for key, _ in COLUMNS[fig_no]]
            lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "## Fits, one per packing (`granrheo fit --offset`)", "",
              "| | fit | ω | n | parameters | γc at search bound |", "|---|---|---|---|---|---|"]
    for row in fits:
        parameters = ", ".join(
            f"{name} = {p['mean']:.4g} (fixed)" if p.get("fixed") else
            f"{name} = {with_error(p)}" for name, p in row["parameters"].items())
        omegas = ", ".join(f"{w:g}" for w in row["omegas"])
        bound = str(row["gamma_c_at_search_bound"]) if row["fit"] != "kelvin-voigt" else ""
        lines.append(f"| {row['dimension']}D | {row['fit']} | {omegas} | {row['packings']} | "
                     f"{parameters} | {bound} |")
    return "\n".join(lines) + "\n"


def read_model_curve(run_dir):
    gamma, stress = read_lissajous(run_dir)
    keep = np.isfinite(stress)
    return float(run_dir.name.removeprefix("omega")), gamma[keep], stress[keep], None, None


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__.split("\n\n")[1])
    root = pathlib.Path(sys.argv[1])
    out = root / "figures"
    out.mkdir(parents=True, exist_ok=True)
    written = []
    tables = {1: [], 2: []}
    for dimension, phi in SYSTEMS:
        for fig_no in (1, 2):
            sweep = root / f"fig{fig_no}-{dimension}d"
            if not (sweep / "sweep.csv").exists():
                continue
            gamma0 = GAMMA0[fig_no]
            by_omega = sweep_table.by_value(sweep_table.done_points(sweep), "shear.omega")
            if not by_omega:
                continue
            tables[fig_no] += table_rows(fig_no, dimension, phi, by_omega)
            curves = [(omega, *ensemble_curve(points, subtract_residual=(fig_no == 1)))
                      for omega, points in by_omega.items()]
            title = (f"Fig. {fig_no}: {dimension}D, $\\phi = {phi}$, $\\gamma_0 = {gamma0:g}$, "
                     f"{packings_text(curves)}")
            if fig_no == 1:
                ylabel = (r"$\langle S - S_0\rangle$  [$k/\sigma_0$]"
                          "\n" r"($S_0$: each packing's residual stress)")
            else:
                ylabel = r"$\langle S\rangle$  [$k/\sigma_0$]"
            written.append(figure(curves, title, out / f"fig{fig_no}-{dimension}d", gamma0,
                                  ylabel))
            if fig_no == 2:
                # The slow curves are small beside omega = 1e-1: a panel of their own.
                slow = [c for c in curves if c[0] <= 1e-3]
                if slow:
                    written.append(figure(slow, title + r", $\omega \leq 10^{-3}$",
                                          out / f"fig2-{dimension}d-slow", gamma0, ylabel))
    model_runs = sorted(p for p in (root / "fig3").glob("omega*") if p.is_dir())
    if model_runs:
        curves = [read_model_curve(run) for run in model_runs]
        ylabel = r"$S$  [$k/\sigma_0$]"
        written.append(figure(curves, "Fig. 3: model, $G = 0.02$, $\\eta' = 0.06$, "
                              "$\\gamma_c = 0.06$", out / "fig3", 1.0, ylabel))
        slow = [c for c in curves if c[0] <= 1e-3]
        if slow:
            written.append(figure(slow, r"Fig. 3: model, $\omega \leq 10^{-3}$",
                                  out / "fig3-slow", 1.0, ylabel))
    fits = fit_rows(root)
    (out / "tables.md").write_text(markdown(tables[1], tables[2], fits))
    (out / "tables.json").write_text(json.dumps(
        sweep_table.finite_or_none({"fig1": tables[1], "fig2": tables[2], "fits": fits}),
        indent=2, allow_nan=False) + "\n")
    for path in written + [out / "tables.md", out / "tables.json"]:
        print(path)


if __name__ == "__main__":
    main()
