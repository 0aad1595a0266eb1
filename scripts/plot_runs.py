#!/usr/bin/python3
"""Figure of granrheo runs, the one their strain protocol calls for.

Reads RUN_DIR/config.toml of each run (DEM runs from `granrheo run`, model runs from `granrheo
model`, drawn dashed), and by shear.protocol, which must be the same for every run:
  oscillatory       the Lissajous curve S(gamma) from timeseries.csv, transient rows dropped
                    unless --all; one curve per run;
  steady            the flow curve S against the rate (log axes), one point per run from
                    summary.json's analysis.flow with S_stderr as error bar; runs that differ
                    only in rate (and strain) are one curve;
  amplitude-sweep   G' (solid) and G'' (dashed) against gamma0 (log axes), from summary.json's
  frequency-sweep   analysis.points; against omega for a frequency sweep; one pair per run;
  relaxation        G(t) = S / gamma0 after the ramp against t (log axis), from relaxation.csv.
A linear stress axis replaces the log one where a value to draw is not positive.

The legend names what differs between the curves drawn (their config.toml values: dimension,
phi, N, omega, gamma0, the model, ...), the values they share that define the protocol as its
title; a single curve is labelled by those defining values. The legend, as drawn (mathtext), is
also written to OUT with the suffix .legend.txt, one entry a line, after a line "title: ..."
when it has a title. Writes OUT (.png), and the same name with .pdf.

Usually run through `granrheo plot`; exit code 2 means bad input (one line on stderr).
"""

import argparse
import csv
import json
import math
import pathlib
import sys
import tomllib

PROTOCOLS = ("oscillatory", "steady", "relaxation", "amplitude-sweep", "frequency-sweep")

# The default figure name per protocol (granrheo plot names the same).
FIGURE = {
    "oscillatory": "lissajous",
    "steady": "flow_curve",
    "relaxation": "relaxation",
    "amplitude-sweep": "moduli",
    "frequency-sweep": "moduli",
}

# The [shear] keys each protocol reads (src/io/config.hpp). For steady shear the rate is the
# abscissa and strain, transient_strain only the length of a run, so none of them tells curves
# apart.
SHEAR_KEYS = {
    "oscillatory": ("omega", "gamma0", "cycles", "transient_cycles"),
    "steady": (),
    "relaxation": ("gamma0", "ramp_time", "duration"),
    "amplitude-sweep": ("omega", "gamma0_min", "gamma0_max", "points", "cycles",
                        "transient_cycles"),
    "frequency-sweep": ("gamma0", "omega_max", "omega_min", "points", "cycles",
                        "transient_cycles"),
}

# The keys of a DEM run's packing and engine, in legend order; a model run has none of them
# (its config.toml carries the defaults, which mean nothing for a model).
DEM_KEYS = (
    ("system", "dimension"), ("system", "phi"), ("system", "n"), ("system", "diameters"),
    ("system", "species"), ("system", "seed"), ("contact", "k"), ("contact", "eta"),
    ("integrator", "dt"), ("integrator", "velocity_corrections"), ("neighbor", "skin"),
    ("preparation", "force_tolerance"), ("preparation", "max_iterations"),
    ("ensemble", "samples"),
)

# What labels a curve when nothing differs, and titles the legend when something does.
HEADLINE = {
    "oscillatory": (("shear", "omega"), ("shear", "gamma0")),
    "steady": (("system", "dimension"), ("system", "phi")),
    "relaxation": (("shear", "gamma0"),),
    "amplitude-sweep": (("shear", "omega"),),
    "frequency-sweep": (("shear", "gamma0"),),
}

MODEL = ("model", "name")

# Mathtext symbols; a key without one is written as its name.
SYMBOL = {
    ("shear", "omega"): r"\omega", ("shear", "gamma0"): r"\gamma_0",
    ("shear", "gamma0_min"): r"\gamma_{0,\min}", ("shear", "gamma0_max"): r"\gamma_{0,\max}",
    ("shear", "omega_min"): r"\omega_{\min}", ("shear", "omega_max"): r"\omega_{\max}",
    ("shear", "ramp_time"): r"t_\mathrm{ramp}",
    ("system", "phi"): r"\phi", ("system", "n"): "N",
    ("contact", "k"): "k", ("contact", "eta"): r"\eta", ("integrator", "dt"): r"\Delta t",
    ("model", "G"): "G", ("model", "eta"): r"\eta", ("model", "eta_prime"): r"\eta'",
    ("model", "gamma_c"): r"\gamma_c", ("model", "p"): "p",
}


def fail(message, code=2):
    print(f"granrheo: error: {message}", file=sys.stderr)
    sys.exit(code)


def read_config(run):
    path = run / "config.toml"
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except OSError as error:
        fail(f"{path}: {error.strerror}")
    except tomllib.TOMLDecodeError as error:
        fail(f"{path}: {error}")


def read_csv(path, columns):
    """The rows of a CSV file that has `columns`, each with its line number for messages."""
    rows = []
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            missing = set(columns) - set(reader.fieldnames or [])
            if missing:
                fail(f"{path}:1: no column '{sorted(missing)[0]}' in the header")
            for line, row in enumerate(reader, start=2):
                rows.append((line, row))
    except OSError as error:
        fail(f"{path}: {error.strerror}")
    return rows


def read_summary_analysis(run, key, protocol):
    path = run / "summary.json"
    try:
        with open(path) as f:
            summary = json.load(f)
    except OSError as error:
        fail(f"{path}: {error.strerror}")
    except json.JSONDecodeError as error:
        fail(f"{path}: {error}")
    analysis = summary.get("analysis") if isinstance(summary, dict) else None
    if not isinstance(analysis, dict) or key not in analysis:
        fail(f"{path}: no analysis.{key} (not a completed {protocol} run?)")
    return analysis[key]


def number(value):
    """A summary.json number (null is how it writes NaN) as a float, NaN for anything else."""
    return float(value) if isinstance(value, (int, float)) else math.nan


def read_lissajous(run, keep_transient):
    path = run / "timeseries.csv"
    rows = read_csv(path, ("transient", "gamma", "S"))
    gamma, stress = [], []
    for line, row in rows:
        try:
            if row["transient"] == "1" and not keep_transient:
                continue
            gamma.append(float(row["gamma"]))
            stress.append(float(row["S"]))
        except (TypeError, ValueError):
            fail(f"{path}:{line}: not a number")
    if not gamma:
        fail(f"{path}: no rows to plot (all transient? try --all)")
    return {"gamma": gamma, "S": stress}


def read_flow(run):
    flow = read_summary_analysis(run, "flow", "steady")
    point = {key: number(flow.get(key)) for key in ("rate", "S_mean", "S_stderr")}
    if not (point["rate"] > 0 and math.isfinite(point["S_mean"])):
        fail(f"{run / 'summary.json'}: analysis.flow has no finite rate and S_mean")
    if not math.isfinite(point["S_stderr"]):
        point["S_stderr"] = 0.0
    return point


def read_sweep(run, protocol):
    points = read_summary_analysis(run, "points", protocol)
    abscissa = "gamma0" if protocol == "amplitude-sweep" else "omega"
    # A point without a whole measured cycle has no moduli ("cycles": 0): left out.
    drawn = sorted(
        (number(p.get(abscissa)), number(p.get("G_storage")), number(p.get("G_loss")))
        for p in points if isinstance(p, dict) and math.isfinite(number(p.get("G_storage"))))
    if not drawn:
        fail(f"{run / 'summary.json'}: no point of analysis.points has moduli (no whole cycle?)")
    return {"x": [p[0] for p in drawn], "G_storage": [p[1] for p in drawn],
            "G_loss": [p[2] for p in drawn]}


def read_relaxation(run):
    path = run / "relaxation.csv"
    rows = read_csv(path, ("t_since_ramp", "G"))
    t, modulus = [], []
    for line, row in rows:
        try:
            time, value = float(row["t_since_ramp"]), float(row["G"])
        except (TypeError, ValueError):
            fail(f"{path}:{line}: not a number")
        if time > 0:  # the log time axis has no place for t = 0
            t.append(time)
            modulus.append(value)
    if not t:
        fail(f"{path}: no rows after the ramp to plot")
    return {"t": t, "G": modulus}


def facts(config, protocol):
    """The (section, key) -> value pairs that may tell this run's curve from another's."""
    model = config.get("model")
    out = {MODEL: model.get("name") if isinstance(model, dict) else None}
    shear = config.get("shear", {})
    for key in SHEAR_KEYS[protocol]:
        if key in shear:
            out[("shear", key)] = shear[key]
    if isinstance(model, dict):
        for key, value in model.items():
            if key != "name":
                out[("model", key)] = value
    else:
        for section, key in DEM_KEYS:
            if key in config.get(section, {}):
                out[(section, key)] = config[section][key]
    return out


def tex_number(x):
    """1e-2 -> 10^{-2}, 1 -> 1, 0.05 -> 0.05 (mathtext)."""
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return str(x)
    if x > 0:
        exponent = math.log10(x)
        if abs(exponent - round(exponent)) < 1e-9 and round(exponent) != 0:
            return f"10^{{{round(exponent)}}}"
    return f"{x:g}"


def describe(key, value):
    if key == ("system", "dimension"):
        return f"{value}D"
    if key in SYMBOL:
        return rf"${SYMBOL[key]} = {tex_number(value)}$"
    return f"{key[1].replace('_', ' ')} = {tex_number(value)}"


def ordered_keys(items):
    """Every key of the items' facts, in a fixed order: shear, then packing, then model."""
    order = [("shear", key) for keys in SHEAR_KEYS.values() for key in keys]
    order += list(DEM_KEYS)
    order += sorted({k for item in items for k in item if k[0] == "model" and k != MODEL})
    seen, out = set(), []
    for key in order:
        if key not in seen:
            seen.add(key)
            out.append(key)
    return out


def labels(items, protocol):
    """Legend entries for the curves' facts, and the legend's title (or None).

    A key counts as differing when every curve has it and not all have the same value (a key
    that only some have, such as a model's parameter beside a DEM run, says nothing about the
    others). The model's name counts whenever it differs, "DEM" for a DEM run.
    """
    keys = [k for k in ordered_keys(items) if all(k in item for item in items)]
    differing = [k for k in keys if len({repr(item[k]) for item in items}) > 1]
    names_differ = len({item[MODEL] for item in items}) > 1
    headline = [k for k in HEADLINE[protocol] if all(k in item for item in items)]
    entries = []
    for item in items:
        if differing or names_differ:
            text = ", ".join(describe(k, item[k]) for k in differing)
            if names_differ:
                name = item[MODEL] or "DEM"
                text = f"{text} ({name})" if text else name
        else:
            text = ", ".join(describe(k, item[k]) for k in headline if k in item)
            if item[MODEL]:
                text = f"{text} ({item[MODEL]})" if text else item[MODEL]
        entries.append(text)
    title = None
    if differing or names_differ:
        shared = [k for k in headline if k not in differing]
        title = ", ".join(describe(k, items[0][k]) for k in shared) or None
    return entries, title


def stress_unit(configs):
    # Stress is force per area in 3D (k sigma0 / sigma0^2) and force per length in 2D.
    dimensions = {config.get("system", {}).get("dimension", 3) for config in configs}
    return r"k/\sigma_0" if dimensions == {3} else (r"k" if dimensions == {2} else None)


def with_unit(symbol, unit):
    return rf"${symbol}$ [${unit}$]" if unit else rf"${symbol}$"


def log_if_positive(ax, values):
    if values and all(v > 0 for v in values):
        ax.set_yscale("log")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", metavar="RUN_DIR", help="granrheo run directory")
    parser.add_argument("--out", default=None,
                        help="PNG file; the PDF goes next to it (default RUN_DIR/<figure>.png: "
                        "lissajous, flow_curve, moduli or relaxation)")
    parser.add_argument("--title", default=None, help="figure title")
    parser.add_argument("--all", action="store_true",
                        help="keep the transient rows (oscillatory runs)")
    parser.add_argument("--quiet", action="store_true", help="do not print the written paths")
    args = parser.parse_args(argv)

    dirs = [pathlib.Path(d) for d in args.runs]
    configs = [read_config(d) for d in dirs]
    protocols = [config.get("shear", {}).get("protocol", "oscillatory") for config in configs]
    protocol = protocols[0]
    for d, other in zip(dirs, protocols):
        if other != protocol:
            fail(f"{d}: shear.protocol is '{other}' but {dirs[0]} is '{protocol}'; a figure "
                 "draws one protocol")
    if protocol not in PROTOCOLS:
        fail(f"{dirs[0] / 'config.toml'}: unknown shear.protocol '{protocol}'")

    png = pathlib.Path(args.out) if args.out else dirs[0] / f"{FIGURE[protocol]}.png"
    if png.suffix != ".png":
        fail(f"--out: expected a file name ending in .png, got '{png}'")
    pdf = png.with_suffix(".pdf")
    legend_text = png.with_suffix(".legend.txt")

    # Every file is read before matplotlib loads: bad input fails fast and alike.
    run_facts = [facts(config, protocol) for config in configs]
    if protocol == "steady":
        # One curve per set of runs alike but for the rate, in the order first given.
        curves = {}
        for d, item in zip(dirs, run_facts):
            curve = curves.setdefault(repr(sorted(item.items())),
                                      {"facts": item, "points": [], "model": item[MODEL]})
            curve["points"].append(read_flow(d))
        curves = list(curves.values())
        for curve in curves:
            curve["points"].sort(key=lambda p: p["rate"])
    else:
        curves = []
        for d, item in zip(dirs, run_facts):
            if protocol == "oscillatory":
                data = read_lissajous(d, args.all)
            elif protocol == "relaxation":
                data = read_relaxation(d)
            else:
                data = read_sweep(d, protocol)
            curves.append({"facts": item, "data": data, "model": item[MODEL]})
    entries, legend_title = labels([curve["facts"] for curve in curves], protocol)

    try:
        import matplotlib
    except ImportError:
        fail(f"matplotlib is not installed for {sys.executable}", code=1)
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    plt.rcParams.update({
        "font.family": "serif",
        "font.serif": ["STIXGeneral", "Times New Roman", "DejaVu Serif"],
        "mathtext.fontset": "stix",
        "font.size": 9,
        "axes.labelsize": 9,
        "legend.fontsize": 7,
        "xtick.labelsize": 8,
        "ytick.labelsize": 8,
        "xtick.direction": "in",
        "ytick.direction": "in",
        "xtick.top": True,
        "ytick.right": True,
        "xtick.minor.visible": True,
        "ytick.minor.visible": True,
        "axes.linewidth": 0.6,
        "lines.linewidth": 1.0,
        "legend.frameon": False,
        "savefig.bbox": "tight",
        "savefig.pad_inches": 0.02,
    })
    fig, ax = plt.subplots(figsize=(3.4, 2.6))  # one column of a two-column journal page
    unit = stress_unit(configs)
    handles = []
    for curve, label in zip(curves, entries):
        style = "--" if curve["model"] else "-"
        if protocol == "oscillatory":
            data = curve["data"]
            handles += ax.plot(data["gamma"], data["S"], linestyle=style, label=label)
        elif protocol == "steady":
            points = curve["points"]
            drawn = ax.errorbar([p["rate"] for p in points], [p["S_mean"] for p in points],
                                yerr=[p["S_stderr"] for p in points], linestyle=style, marker="o",
                                markersize=3, capsize=2, label=label)
            handles.append(drawn)
        elif protocol == "relaxation":
            data = curve["data"]
            handles += ax.plot(data["t"], data["G"], linestyle=style, label=label)
        else:
            data = curve["data"]
            (line,) = ax.plot(data["x"], data["G_storage"], linestyle="-", marker="o",
                              markersize=3, label=label)
            ax.plot(data["x"], data["G_loss"], linestyle="--", marker="s", markersize=3,
                    markerfacecolor="none", color=line.get_color())
            handles.append(line)

    if protocol == "oscillatory":
        ax.axhline(0.0, color="0.6", linewidth=0.4, zorder=0)
        ax.set_xlabel(r"$\gamma$")
        ax.set_ylabel(with_unit("S", unit))
    elif protocol == "steady":
        ax.set_xscale("log")
        log_if_positive(ax, [p["S_mean"] for c in curves for p in c["points"]])
        ax.set_xlabel(r"$\dot\gamma$")
        ax.set_ylabel(with_unit("S", unit))
    elif protocol == "relaxation":
        ax.set_xscale("log")
        ax.axhline(0.0, color="0.6", linewidth=0.4, zorder=0)
        ax.set_xlabel(r"$t - t_\mathrm{ramp}$")
        ax.set_ylabel(with_unit(r"G(t)", unit))
    else:
        ax.set_xscale("log")
        log_if_positive(ax, [v for c in curves for key in ("G_storage", "G_loss")
                             for v in c["data"][key]])
        ax.set_xlabel(r"$\gamma_0$" if protocol == "amplitude-sweep" else r"$\omega$")
        ax.set_ylabel(with_unit(r"G', G''", unit))
        # The line style says which modulus, the colour which run.
        for name, style, marker, face in (("$G'$", "-", "o", None), ("$G''$", "--", "s", "none")):
            handles.append(Line2D([], [], color="0.3", linestyle=style, marker=marker,
                                  markersize=3, markerfacecolor=face, label=name))
            entries.append(name)
    if args.title:
        ax.set_title(args.title, fontsize=9)
    # Below the axes: the curves fill the frame, and any corner would hide part of one.
    ax.legend(handles=handles, labels=entries, title=legend_title, title_fontsize=7,
              loc="upper center", bbox_to_anchor=(0.5, -0.17), ncol=1, handlelength=2.5)
    legend_lines = ([f"title: {legend_title}"] if legend_title else []) + entries
    try:
        png.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(png, dpi=300)
        fig.savefig(pdf)
        legend_text.write_text("".join(line + "\n" for line in legend_lines))
    except OSError as error:
        fail(f"{error.filename}: {error.strerror}", code=1)
    if not args.quiet:
        print(png)
        print(pdf)
        print(legend_text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
