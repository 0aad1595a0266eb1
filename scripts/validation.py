#!/usr/bin/python3
"""The validation study: time step, system size, cycle-to-cycle drift and energy balance.

Reads collected `granrheo sweep` directories (studies/validation/*.toml; any number, in any
order): DIR/sweep.csv, DIR/sweep.json and each done point's DIR/points/NAME/{summary.json,
timeseries.csv}. A directory's role is read off its points, not its name:

  cycles     points with shear.transient_cycles = 0: every cycle kept, analysed one by one
  time step  the other points, grouped by (dimension, N, gamma0, omega): a group with more than
             one scheme (integrator.dt, integrator.velocity_corrections)
  size       the other points at the production scheme (--dt, --corrections: the paper's 0.2
             and one correction), grouped by (dimension, gamma0, omega): a group with more
             than one N (the timestep sweep's N = 4000 points join the size sweeps' here)

For each point:
  plateau    mean S over the measured rows (transient = 0) with gamma_dot > 0 and
             0.3 gamma0 < gamma < 1.7 gamma0: the rising branch's plateau (gamma runs from 0 to
             2 gamma0, gamma = gamma0 (1 - cos omega t))
  G', G'', W sweep.csv's G_storage, G_loss, energy_per_cycle (the run's own harmonic analysis
             over the measured cycles); per cycle (cycles study) the same fit on that cycle's
             rows: S = S0 + sum_{n<=9} a_n sin n theta + b_n cos n theta, trapezoid-weighted,
             G' = -b_1 / gamma0, G'' = a_1 / gamma0 (analysis/oscillatory.hpp)
  R / W_b    the energy balance over the measured rows: W_b = V int S gamma_dot dt (the
             boundary's work), Dis = int D dt (the dashpots), both by the trapezoid over the
             rows, dE the change of E_el + E_kin from the first row to the last,
             R = W_b - Dis - dE. Rows are every output.every steps; where that is 1 the
             trapezoid is the scheme's own rule (tests/physics/energy_balance_test.cpp) and R is
             the scheme's residual alone, otherwise R also holds the row sampling's trapezoid
             error, estimated by the same integral over every second row (|I_h - I_2h| / W_b).

Over the packings of each combination: mean and standard error (sample standard deviation over
sqrt(n)). The time step compares each scheme with the reference, the smallest dt with one
correction, by paired differences over the packing seeds (the packing is prepared before the
shear, so a seed gives the same packing at every dt; checked by the packing file's name): the
difference's mean in percent of the reference and in units of its own standard error. The size
compares each N with the largest (unpaired: another N is another packing). The cycles study
gives each cycle's values, the paired cycle-to-cycle changes, the transient cycles after which
every change stays below the packing-to-packing standard error (and, less strict, within twice
its own standard error), and the drift over the second half of the cycles.

Writes OUT/validation.md (markdown blocks between <!-- validation:NAME --> markers, the ones
docs/validation.md holds; --fill FILE replaces those blocks of FILE), OUT/validation.json and
the figures OUT/validation-{timestep,size,cycles}.png; prints the markdown. OUT (--out) is the
one DIR, or the directory above several.
"""

import argparse
import csv
import json
import math
import os
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import doc_tables  # noqa: E402  (the formatting of docs/ tables)
import sweep_table  # noqa: E402  (finite_or_none: JSON without NaN)
from doc_tables import g, pm, table  # noqa: E402

QUANTITIES = [  # (key, markdown name, figure label)
    ("plateau", "plateau S", "plateau $S$"),
    ("G_storage", "G′", "$G'$"),
    ("G_loss", "G″", "$G''$"),
    ("energy_per_cycle", "W per cycle", "energy per cycle"),
]
NMAX = 9  # harmonics of the per-cycle fit, as the run's analysis (analysis/oscillatory.hpp)


def fail(message):
    print(f"validation.py: error: {message}", file=sys.stderr)
    sys.exit(2)


def warn(message):
    print(f"validation.py: warning: {message}", file=sys.stderr)


# ---------------------------------------------------------------------------------------------
# Reading


def read_config(point):
    """The point's resolved config: summary.json's copy (output.every resolved), else
    config.toml."""
    summary = json.loads((point / "summary.json").read_text())
    config = summary.get("config")
    if config is None:
        import tomllib
        config = tomllib.loads((point / "config.toml").read_text())
    return summary, config


def read_timeseries(path):
    with open(path) as handle:
        header = handle.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, i] for i, name in enumerate(header)}


def read_points(root):
    """The done points of one collected sweep directory, each a dict of its parameters and
    sweep.csv's results, with its directory."""
    try:
        with open(root / "sweep.csv", newline="") as handle:
            rows = list(csv.DictReader(handle))
        json.loads((root / "sweep.json").read_text())
    except (OSError, ValueError) as error:
        fail(f"{root}: not a collected sweep ({error})")
    points, skipped = [], 0
    for row in rows:
        if row.get("status") != "done":
            skipped += 1
            continue
        path = root / "points" / row["name"]
        try:
            summary, config = read_config(path)
        except (OSError, ValueError) as error:
            warn(f"{path}: skipped ({error})")
            skipped += 1
            continue
        system, shear = config["system"], config["shear"]
        packing = (summary.get("preparation") or {}).get("packing") or system.get("packing", "")
        point = {
            "dir": str(path), "name": row["name"], "seed": int(system["seed"]),
            "dimension": int(system["dimension"]), "n": int(system["n"]),
            "gamma0": float(shear["gamma0"]), "omega": float(shear["omega"]),
            "dt": float(config["integrator"]["dt"]),
            "corrections": int(config["integrator"]["velocity_corrections"]),
            "cycles": float(shear["cycles"]), "transient_cycles": float(shear["transient_cycles"]),
            "box_length": float(summary["box_length"]),
            "packing": os.path.basename(packing),
        }
        for key in ("G_storage", "G_loss", "energy_per_cycle"):
            point[key] = float(row[key]) if row.get(key) not in (None, "") else math.nan
        points.append(point)
    if skipped:
        warn(f"{root}: {skipped} of {len(rows)} points not done, left out")
    return points


# ---------------------------------------------------------------------------------------------
# Per point


def plateau(ts, mask, gamma0):
    gamma = ts["gamma"]
    keep = mask & (ts["gamma_dot"] > 0) & (gamma > 0.3 * gamma0) & (gamma < 1.7 * gamma0)
    return float(ts["S"][keep].mean()) if keep.any() else math.nan


def energy_balance(ts, mask, volume):
    t = ts["t"][mask]
    power = volume * ts["S"][mask] * ts["gamma_dot"][mask]
    if "D" not in ts:
        return None
    rate = ts["D"][mask]
    energy = ts["E_el"][mask] + ts["E_kin"][mask]
    work = float(np.trapz(power, t))
    dissipation = float(np.trapz(rate, t))
    stored = float(energy[-1] - energy[0])
    residual = work - dissipation - stored
    steps = ts["step"][mask]
    every = int(np.median(np.diff(steps))) if len(steps) > 1 else 1
    # The row sampling's share: the same integral over every second row, on the rows
    # 0, 2, ..., 2m (the first 2m + 1 rows). Where rows are every step the row trapezoid is the
    # scheme's exact rule, so it has no sampling error to estimate.
    sampling = 0.0
    if every > 1:
        m = (len(t) - 1) // 2
        f = power - rate
        fine = np.trapz(f[:2 * m + 1], t[:2 * m + 1])
        coarse = np.trapz(f[:2 * m + 1:2], t[:2 * m + 1:2])
        sampling = float(abs(fine - coarse))
    return {"W": work, "Dis": dissipation, "dE": stored, "R": residual,
            "R_W": residual / work if work else math.nan,
            "sampling_W": sampling / abs(work) if work else math.nan, "every": every}


def harmonic_cycle(t, S, gamma_dot, gamma0, omega):
    """G', G'' and the energy of one cycle's rows, as analysis/oscillatory.cpp does on a
    window: trapezoid-weighted least squares on [1, sin n theta, cos n theta] (n <= 9), and
    the trapezoid of S gamma_dot closed by the interval back to the first row."""
    theta = omega * t
    columns = [np.ones_like(t)]
    for m in range(1, NMAX + 1):
        columns += [np.sin(m * theta), np.cos(m * theta)]
    design = np.vstack(columns).T
    dt = np.diff(t)
    weights = 0.5 * (np.concatenate([[0.0], dt]) + np.concatenate([dt, [0.0]]))
    root = np.sqrt(weights)
    coefficients, *_ = np.linalg.lstsq(design * root[:, None], S * root, rcond=None)
    period = 2 * math.pi / omega
    cycles = max(1, round((t[-1] - t[0]) / period))
    closing = t[0] + cycles * period - t[-1]
    work = (np.trapz(S * gamma_dot, t)
            + 0.5 * (S[-1] * gamma_dot[-1] + S[0] * gamma_dot[0]) * closing)
    return {"G_storage": float(-coefficients[2] / gamma0),
            "G_loss": float(coefficients[1] / gamma0), "energy_per_cycle": float(work / cycles)}


def analyse_point(point):
    ts = read_timeseries(pathlib.Path(point["dir"]) / "timeseries.csv")
    volume = point["box_length"] ** point["dimension"]
    measured = ts["transient"] == 0
    if not measured.any():
        warn(f"{point['dir']}: no measured rows")
        return
    point["plateau"] = plateau(ts, measured, point["gamma0"])
    point["balance"] = energy_balance(ts, measured, volume)
    if point["balance"] is None:
        warn(f"{point['dir']}: timeseries.csv has no D column (a binary before the dissipation "
             "rate): no energy balance")
    if point["transient_cycles"] == 0:
        per_cycle = []
        for k in range(int(round(point["cycles"]))):
            rows = measured & (ts["cycle"] == k)
            if rows.sum() <= 2 * NMAX + 1:
                break
            values = harmonic_cycle(ts["t"][rows], ts["S"][rows], ts["gamma_dot"][rows],
                                    point["gamma0"], point["omega"])
            values["plateau"] = plateau(ts, rows, point["gamma0"])
            per_cycle.append(values)
        point["per_cycle"] = per_cycle


# ---------------------------------------------------------------------------------------------
# Statistics


def mean_sem(values):
    values = np.asarray([v for v in values if math.isfinite(v)], dtype=float)
    if len(values) == 0:
        return math.nan, math.nan, 0
    sem = float(values.std(ddof=1) / math.sqrt(len(values))) if len(values) > 1 else math.nan
    return float(values.mean()), sem, len(values)


def value(point, key):
    if key == "R_W":
        return point["balance"]["R_W"] if point.get("balance") else math.nan
    return point.get(key, math.nan)


def paired(test, reference, key):
    """Mean and standard error of test - reference over the seeds both have (same packing), in
    percent of the reference's mean over those seeds, and the unpaired standard error of the
    same difference for comparison."""
    by_seed = {p["seed"]: p for p in reference}
    differences, bases, tests = [], [], []
    for p in test:
        r = by_seed.get(p["seed"])
        if r is None:
            continue
        if p["packing"] and r["packing"] and p["packing"] != r["packing"]:
            warn(f"seed {p['seed']}: packings differ ({p['packing']}, {r['packing']}), not paired")
            continue
        a, b = value(p, key), value(r, key)
        if math.isfinite(a) and math.isfinite(b):
            differences.append(a - b)
            bases.append(b)
            tests.append(a)
    mean, sem, n = mean_sem(differences)
    base = float(np.mean(bases)) if bases else math.nan
    unpaired = math.hypot(mean_sem(tests)[1], mean_sem(bases)[1]) if n > 1 else math.nan
    return {"difference": mean, "sem": sem, "pairs": n,
            "percent": 100 * mean / abs(base) if base else math.nan,
            "sigmas": mean / sem if sem and math.isfinite(sem) and sem > 0 else math.nan,
            "percent_sem": 100 * sem / abs(base) if base else math.nan,
            "unpaired_sem": unpaired}


def unpaired(test, reference, key):
    m1, s1, n1 = mean_sem([value(p, key) for p in test])
    m0, s0, n0 = mean_sem([value(p, key) for p in reference])
    sem = math.hypot(s1, s0)
    return {"difference": m1 - m0, "sem": sem,
            "percent": 100 * (m1 - m0) / abs(m0) if m0 else math.nan,
            "percent_sem": 100 * sem / abs(m0) if m0 else math.nan,
            "sigmas": (m1 - m0) / sem if sem and math.isfinite(sem) and sem > 0 else math.nan}


# ---------------------------------------------------------------------------------------------
# Formatting


def deviation(d):
    if not math.isfinite(d["percent"]):
        return "–"
    if math.isfinite(d["sigmas"]):
        sigmas = f"{d['sigmas']:+.1f}σ"
    else:
        sigmas = "n = 1" if d.get("pairs", 2) < 2 else "σ = 0"
    return f"{d['percent']:+.2f} % ({sigmas})".replace("-", "−")


def block(name, body):
    return doc_tables.block(f"validation:{name}", body)


def scheme(dt, corrections):
    return f"{g(dt)}, {corrections}"


# ---------------------------------------------------------------------------------------------
# Studies


def group(points, keys):
    groups = {}
    for p in points:
        groups.setdefault(tuple(p[k] for k in keys), []).append(p)
    return dict(sorted(groups.items()))


def timestep_study(points):
    results = []
    groups = group(points, ("dimension", "n", "gamma0", "omega"))
    for (dimension, n, gamma0, omega), members in groups.items():
        schemes = group(members, ("dt", "corrections"))
        if len(schemes) < 2:
            continue
        ones = [s for s in schemes if s[1] == 1]
        reference = min(ones) if ones else min(schemes)
        entry = {"dimension": dimension, "n": n, "gamma0": gamma0, "omega": omega,
                 "reference": {"dt": reference[0], "corrections": reference[1]}, "schemes": []}
        for (dt, corrections), ps in sorted(schemes.items(), key=lambda kv: (-kv[0][0], kv[0][1])):
            row = {"dt": dt, "corrections": corrections, "packings": len(ps), "values": {},
                   "deviations": {}}
            for key, *_ in QUANTITIES + [("R_W",)]:
                mean, sem, _ = mean_sem([value(p, key) for p in ps])
                row["values"][key] = {"mean": mean, "sem": sem}
                if (dt, corrections) != reference and key != "R_W":
                    row["deviations"][key] = paired(ps, schemes[reference], key)
            entry["schemes"].append(row)
        results.append(entry)
    return results


def size_study(points, production):
    results = []
    chosen = [p for p in points if (p["dt"], p["corrections"]) == production]
    groups = group(chosen, ("dimension", "gamma0", "omega"))
    for (dimension, gamma0, omega), members in groups.items():
        sizes = group(members, ("n",))
        if len(sizes) < 2:
            continue
        largest = max(sizes)
        entry = {"dimension": dimension, "gamma0": gamma0, "omega": omega,
                 "reference_n": largest[0], "sizes": []}
        for (n,), ps in sizes.items():
            row = {"n": n, "packings": len(ps), "values": {}, "deviations": {}}
            for key, *_ in QUANTITIES + [("R_W",)]:
                mean, sem, _ = mean_sem([value(p, key) for p in ps])
                row["values"][key] = {"mean": mean, "sem": sem}
                if (n,) != largest and key != "R_W":
                    row["deviations"][key] = unpaired(ps, sizes[largest], key)
            entry["sizes"].append(row)
        results.append(entry)
    return results


def transient_cycles(changes, bounds):
    """The smallest m such that every change q_k - q_{k-1}, k > m, is below its bound; None if
    even the last one is not. changes[i] and bounds[i] belong to k = i + 1."""
    m = len(changes)
    for i in range(len(changes) - 1, -1, -1):
        if not (abs(changes[i]) < bounds[i]):
            break
        m = i
    return None if m == len(changes) else m


def cycles_study(points):
    results = []
    keys = ("dimension", "n", "gamma0", "omega", "dt", "corrections")
    for key, members in group(points, keys).items():
        cycles = min(len(p.get("per_cycle", [])) for p in members)
        if cycles < 2:
            continue
        dimension, n, gamma0, omega, dt, corrections = key
        entry = {"dimension": dimension, "n": n, "gamma0": gamma0, "omega": omega, "dt": dt,
                 "corrections": corrections, "packings": len(members), "cycles": cycles,
                 "per_cycle": [], "transient": {}, "transient_2sigma": {}, "drift": {}}
        series = {}
        for q, *_ in QUANTITIES:
            series[q] = np.array([[p["per_cycle"][k][q] for k in range(cycles)] for p in members])
        for k in range(cycles):
            row = {"cycle": k, "values": {}, "changes": {}}
            for q, *_ in QUANTITIES:
                mean, sem, _ = mean_sem(series[q][:, k])
                row["values"][q] = {"mean": mean, "sem": sem}
                if k > 0:
                    dm, ds, _ = mean_sem(series[q][:, k] - series[q][:, k - 1])
                    row["changes"][q] = {"mean": dm, "sem": ds,
                                         "percent": 100 * dm / abs(mean) if mean else math.nan,
                                         "over_sem": abs(dm) / sem if sem else math.nan}
            entry["per_cycle"].append(row)
        for q, *_ in QUANTITIES:
            changes = [entry["per_cycle"][k]["changes"][q] for k in range(1, cycles)]
            sems = [entry["per_cycle"][k]["values"][q]["sem"] for k in range(1, cycles)]
            m = transient_cycles([c["mean"] for c in changes], sems)
            entry["transient"][q] = m
            # Where a cycle's own fluctuation is as large as the packings' spread (plastic
            # cycles), a stationary series still has changes above that standard error at
            # random; the second count asks only that every later change be within twice its
            # own (paired) standard error, i.e. no systematic change.
            entry["transient_2sigma"][q] = transient_cycles(
                [c["mean"] for c in changes], [2 * c["sem"] for c in changes])
            # Drift: each packing's least-squares slope over the second half of the cycles
            # (after the transient wherever that is at most half the run; a slope from m on
            # would mix the end of the transient into it where m is 0), mean over the packings.
            first = cycles // 2
            ks = np.arange(first, cycles)
            if len(ks) >= 2:
                slopes = [np.polyfit(ks, s[first:], 1)[0] for s in series[q]]
                mean, sem, _ = mean_sem(slopes)
                level = abs(float(series[q][:, first:].mean())) or math.nan
                entry["drift"][q] = {"from_cycle": int(first), "slope": mean, "sem": sem,
                                     "percent_per_cycle": 100 * mean / level,
                                     "percent_per_cycle_sem": 100 * sem / level,
                                     "sigmas": mean / sem if sem and sem > 0 else math.nan}
        results.append(entry)
    return results


def balance_table(points):
    rows = []
    keys = ("dimension", "n", "gamma0", "omega", "dt", "corrections", "transient_cycles", "cycles")
    for key, ps in group(points, keys).items():
        with_balance = [p for p in ps if p.get("balance")]
        if not with_balance:
            continue
        r_w = [p["balance"]["R_W"] for p in with_balance]
        mean, sem, _ = mean_sem(r_w)
        rows.append({"dimension": key[0], "n": key[1], "gamma0": key[2], "omega": key[3],
                     "dt": key[4], "corrections": key[5],
                     "measured_cycles": key[7] - key[6], "packings": len(with_balance),
                     "every": max(p["balance"]["every"] for p in with_balance),
                     "R_W": {"mean": mean, "sem": sem},
                     "max_abs_R_W": float(max(abs(x) for x in r_w)),
                     "max_sampling_W": float(max(p["balance"]["sampling_W"]
                                                 for p in with_balance))})
    return rows


# ---------------------------------------------------------------------------------------------
# Markdown


def markdown(timestep, size, cycles, balance, production):
    blocks = {}
    names = [name for _, name, _ in QUANTITIES]

    if timestep:
        rows = []
        for e in timestep:
            for s in e["schemes"]:
                rows.append([g(e["omega"]), e["n"], scheme(s["dt"], s["corrections"]),
                             s["packings"]] + [pm(**s["values"][q]) for q, *_ in QUANTITIES])
        body = table(["ω", "N", "Δt, corrections", "packings"] + names, rows)
        body += ("\n\nMean ± standard error over the packings; γ0 = "
                 + ", ".join(sorted({g(e["gamma0"]) for e in timestep})) + ".")
        blocks["timestep-values"] = body
        rows, ratios = [], []
        for e in timestep:
            for s in e["schemes"]:
                if not s["deviations"]:
                    continue
                rows.append([g(e["omega"]), e["n"], scheme(s["dt"], s["corrections"]),
                             min(d["pairs"] for d in s["deviations"].values())]
                            + [deviation(s["deviations"][q]) for q, *_ in QUANTITIES])
                ratios += [d["unpaired_sem"] / d["sem"] for d in s["deviations"].values()
                           if d["sem"] and math.isfinite(d["sem"] * d["unpaired_sem"])]
        references = sorted({scheme(e["reference"]["dt"], e["reference"]["corrections"])
                             for e in timestep})
        body = table(["ω", "N", "Δt, corrections", "pairs"] + names, rows)
        body += ("\n\nEach scheme against the reference (Δt, corrections = "
                 + "; ".join(references) + ") by paired differences over the packing seeds "
                 "(a seed is the same packing at every Δt: it is prepared before the shear): "
                 "the mean difference in percent of "
                 "the reference, and in units of its standard error. The reference is the finest "
                 "Δt, not an extrapolation to Δt → 0: that would assume the asymptotic Δt² "
                 "regime, which tests/physics/energy_balance_test.cpp finds only below Δt = 0.05 "
                 "(the stiffest dashpot modes have c Δt near 1.4 at Δt = 0.2), and runs at "
                 "different Δt part ways after plastic events, so their differences are partly "
                 "sample noise that no power of Δt describes.")
        if ratios:
            body += (f" Pairing makes the standard error of a difference {np.median(ratios):.1f} "
                     f"times smaller than the unpaired one (median over the cells; "
                     f"{min(ratios):.1f}–{max(ratios):.1f}).")
        blocks["timestep-deviations"] = body

    if size:
        rows = []
        for e in size:
            for s in e["sizes"]:
                rows.append([g(e["omega"]), s["n"], s["packings"]]
                            + [pm(**s["values"][q]) for q, *_ in QUANTITIES])
        body = table(["ω", "N", "packings"] + names, rows)
        body += (f"\n\nΔt, corrections = {scheme(*production)}; mean ± standard error over the "
                 "packings.")
        blocks["size-values"] = body
        rows = []
        for e in size:
            for s in e["sizes"]:
                if s["deviations"]:
                    rows.append([g(e["omega"]), f"{s['n']} against {e['reference_n']}"]
                                + [deviation(s["deviations"][q]) for q, *_ in QUANTITIES])
        body = table(["ω", "N"] + names, rows)
        body += ("\n\nEach N against the largest at that ω: the difference of the means in "
                 "percent of the largest N's, and in units of the combined standard error "
                 "√(s.e.₁² + s.e.₂²) (unpaired: another N is another packing).")
        blocks["size-deviations"] = body

    if cycles:
        parts, changes, summary = [], [], []
        for e in cycles:
            title = (f"γ0 = {g(e['gamma0'])}, ω = {g(e['omega'])}, N = {e['n']}, "
                     f"Δt = {g(e['dt'])}, {e['packings']} packings")
            rows = [[r["cycle"]] + [pm(**r["values"][q]) for q, *_ in QUANTITIES]
                    for r in e["per_cycle"]]
            parts.append(f"**{title}**\n\n" + table(["cycle"] + names, rows))
            rows = []
            for r in e["per_cycle"][1:]:
                cells = []
                for q, *_ in QUANTITIES:
                    c = r["changes"][q]
                    cells.append(f"{c['percent']:+.2f} % ({c['over_sem']:.1f})".replace("-", "−")
                                 if math.isfinite(c["percent"]) else "–")
                rows.append([f"{r['cycle'] - 1} → {r['cycle']}"] + cells)
            changes.append(f"**{title}**\n\n" + table(["cycles"] + names, rows))
            for q, name, _ in QUANTITIES:
                m = e["transient"][q]
                d = e["drift"].get(q)
                drift = (f"{pm(d['percent_per_cycle'], d['percent_per_cycle_sem'])} % per "
                         f"cycle, cycles {d['from_cycle']}–{e['cycles'] - 1} "
                         f"({d['sigmas']:+.1f}σ)".replace("-", "−")
                         if d and math.isfinite(d["sigmas"]) else "–")
                m2 = e["transient_2sigma"][q]
                summary.append([g(e["gamma0"]), name,
                                m if m is not None else f"more than {e['cycles'] - 2}",
                                m2 if m2 is not None else f"more than {e['cycles'] - 2}", drift])
        blocks["cycles-values"] = "\n\n".join(parts) + (
            "\n\nEvery cycle of the run, the first from the prepared packing at rest; G′, G″ and "
            "W from the first harmonic fit and the trapezoid of S γ̇ on that cycle's rows alone; "
            "mean ± standard error over the packings.")
        blocks["cycles-changes"] = "\n\n".join(changes) + (
            "\n\nThe paired change from one cycle to the next, mean over the packings in percent "
            "of the later cycle's mean, and in parentheses its size in units of the later "
            "cycle's packing-to-packing standard error.")
        blocks["cycles-transient"] = table(
            ["γ0", "quantity", "transient cycles: changes below the s.e.",
             "transient cycles: changes within 2σ", "drift, second half"], summary) + (
            "\n\nTransient cycles: the smallest m such that every change after cycle m (from m to "
            "m + 1, and on) is below the packing-to-packing standard error of the later cycle "
            "(the cycles before m are the transient; 0: none needed); the second count asks "
            "only that every later change be within twice its own paired standard error (no "
            "systematic change), which a stationary but fluctuating series passes and the "
            "first often does not. Drift: each packing's least-squares slope over the second "
            "half of the cycles, mean ± standard error over the packings, in percent of their mean "
            "level per cycle, and in units of its standard error.")

    if balance:
        rows = [[b["n"], g(b["omega"]), g(b["gamma0"]), scheme(b["dt"], b["corrections"]),
                 g(b["measured_cycles"]), b["every"], b["packings"], pm(**b["R_W"]),
                 f"{b['max_abs_R_W']:.2e}",
                 f"{b['max_sampling_W']:.1e}" if b["every"] > 1 else "0 (every step)"]
                for b in balance]
        body = table(["N", "ω", "γ0", "Δt, corrections", "cycles", "rows every (steps)",
                      "packings", "R / W_b", "largest \\|R\\| / W_b",  # \| : a | in a cell
                      "row sampling, largest"], rows)
        body += ("\n\nR = W_b − Dis − ΔE over the measured rows: W_b = V ∫ S γ̇ dt (the boundary's "
                 "work) and Dis = ∫ D dt by the trapezoid over the rows, ΔE the change of "
                 "E_el + E_kin. Where the rows are every step the trapezoid is the scheme's own "
                 "rule and R is the scheme's residual alone "
                 "(tests/physics/energy_balance_test.cpp); where they are every k > 1 steps R "
                 "also holds the trapezoid error of the sparse rows, whose size the last column "
                 "estimates: |I_h − I_2h| / W_b, the same integral of V S γ̇ − D over every row "
                 "against every second row (the coarser rule's error, so on the high side).")
        blocks["energy-balance"] = body
    return blocks


def fill(path, blocks):
    doc_tables.fill(path, {f"validation:{name}": body for name, body in blocks.items()}, warn)


# ---------------------------------------------------------------------------------------------
# Figures


def figures(out, timestep, size, cycles):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    written = []
    labels = [(q, label) for q, _, label in QUANTITIES]
    width = lambda columns: max(4.5, 3.4 * columns)

    def log_ticks(axis, values):
        axis.set_xscale("log")
        axis.set_xticks(sorted(set(values)))
        axis.set_xticklabels([g(v) for v in sorted(set(values))])
        axis.minorticks_off()

    if timestep:
        columns = len(timestep)
        figure, axes = plt.subplots(len(labels) + 1, columns,
                                    figsize=(width(columns), 2.2 * (len(labels) + 1)),
                                    squeeze=False, constrained_layout=True)
        for c, e in enumerate(timestep):
            ref = e["reference"]
            for corrections, marker in ((1, "o"), (2, "s"), (3, "^")):
                rows = [s for s in e["schemes"] if s["corrections"] == corrections]
                if not rows:
                    continue
                # Apart a little along dt, so that the error bars of the two schemes do not hide
                # each other.
                dts = np.array([s["dt"] for s in rows]) * (1.0 + 0.03 * (corrections - 1))
                for r, (q, label) in enumerate(labels):
                    ys, es = [], []
                    for s in rows:
                        d = s["deviations"].get(q)
                        ys.append(d["percent"] if d else 0.0)
                        es.append(d["percent_sem"] if d else 0.0)
                    axes[r][c].errorbar(dts, ys, yerr=np.nan_to_num(es), fmt=marker + "-",
                                        markersize=4, capsize=2,
                                        label=f"{corrections} correction"
                                        + ("s" if corrections > 1 else ""))
                ys = [s["values"]["R_W"]["mean"] for s in rows]
                es = [s["values"]["R_W"]["sem"] for s in rows]
                axes[-1][c].errorbar(dts, ys, yerr=np.nan_to_num(es), fmt=marker + "-",
                                     markersize=4, capsize=2)
            for r, (q, label) in enumerate(labels):
                axes[r][c].axhline(0, color="0.6", lw=0.8)
                axes[r][c].set_ylabel(f"{label}: Δ %")
            for axis in axes[:, c]:
                log_ticks(axis, [s["dt"] for s in e["schemes"]])
            axes[-1][c].axhline(0, color="0.6", lw=0.8)
            axes[-1][c].set_ylabel("$R/W_b$")
            axes[0][c].set_title(rf"$\omega = {g(e['omega'])}$, $N = {e['n']}$" "\n"
                                 rf"paired, against $\Delta t = {g(ref['dt'])}$", fontsize="medium")
            axes[-1][c].set_xlabel(r"$\Delta t$")
            axes[0][c].legend(fontsize="x-small")
        path = out / "validation-timestep.png"
        figure.savefig(path, dpi=110)
        plt.close(figure)
        written.append(path)

    if size:
        columns = len(size)
        figure, axes = plt.subplots(len(labels) + 1, columns,
                                    figsize=(width(columns), 2.2 * (len(labels) + 1)),
                                    squeeze=False, constrained_layout=True)
        for c, e in enumerate(size):
            ns = np.array([s["n"] for s in e["sizes"]])
            for r, (q, label) in enumerate(labels + [("R_W", "$R/W_b$")]):
                ys = [s["values"][q]["mean"] for s in e["sizes"]]
                es = np.nan_to_num([s["values"][q]["sem"] for s in e["sizes"]])
                axes[r][c].errorbar(ns, ys, yerr=es, fmt="o-", markersize=4, capsize=2)
                log_ticks(axes[r][c], ns)
                axes[r][c].set_ylabel(label)
            axes[0][c].set_title(rf"$\omega = {g(e['omega'])}$", fontsize="medium")
            axes[-1][c].set_xlabel("$N$")
        path = out / "validation-size.png"
        figure.savefig(path, dpi=110)
        plt.close(figure)
        written.append(path)

    if cycles:
        columns = len(cycles)
        figure, axes = plt.subplots(len(labels), columns,
                                    figsize=(width(columns), 2.2 * len(labels)),
                                    squeeze=False, constrained_layout=True)
        for c, e in enumerate(cycles):
            ks = np.array([r["cycle"] for r in e["per_cycle"]])
            for r, (q, label) in enumerate(labels):
                ys = [row["values"][q]["mean"] for row in e["per_cycle"]]
                es = np.nan_to_num([row["values"][q]["sem"] for row in e["per_cycle"]])
                axes[r][c].errorbar(ks, ys, yerr=es, fmt="o-", markersize=4, capsize=2)
                m = e["transient"][q]
                if m is not None and m > 0:
                    axes[r][c].axvline(m - 0.5, color="0.6", lw=0.8, ls="--")
                axes[r][c].set_ylabel(label)
            axes[0][c].set_title(rf"$\gamma_0 = {g(e['gamma0'])}$, $\omega = {g(e['omega'])}$",
                                 fontsize="medium")
            axes[-1][c].set_xlabel("cycle")
        path = out / "validation-cycles.png"
        figure.savefig(path, dpi=110)
        plt.close(figure)
        written.append(path)
    return written


# ---------------------------------------------------------------------------------------------


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dirs", metavar="DIR", nargs="+",
                        help="collected granrheo sweep directories")
    parser.add_argument("--out", help="where validation.md, .json and the figures go (default: "
                        "the one DIR, or the directory above several)")
    parser.add_argument("--dt", type=float, default=0.2,
                        help="the production time step, whose points the size study compares (0.2)")
    parser.add_argument("--corrections", type=int, default=1,
                        help="the production scheme's velocity corrections (1)")
    parser.add_argument("--fill", metavar="FILE",
                        help="also replace the <!-- validation:NAME --> blocks of FILE")
    parser.add_argument("--no-figures", action="store_true")
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args(argv)

    roots = [pathlib.Path(d).resolve() for d in args.dirs]
    if args.out:
        out = pathlib.Path(args.out)
    elif len(roots) == 1:
        out = roots[0]
    else:
        out = pathlib.Path(os.path.commonpath([r.parent for r in roots]))
    points, seen = [], set()
    for root in roots:
        for p in read_points(root):
            if p["dir"] not in seen:
                seen.add(p["dir"])
                points.append(p)
    if not points:
        fail("no point is done")
    for p in points:
        analyse_point(p)
    points = [p for p in points if "plateau" in p]

    kept_cycles = [p for p in points if p["transient_cycles"] == 0]
    others = [p for p in points if p["transient_cycles"] != 0]
    production = (args.dt, args.corrections)
    timestep = timestep_study(others)
    size = size_study(others, production)
    cycles = cycles_study(kept_cycles)
    balance = balance_table(points)
    blocks = markdown(timestep, size, cycles, balance, production)
    if not blocks:
        fail("nothing to compare: no group with two schemes, two sizes or kept cycles")

    titles = {"timestep-values": "Time step: values",
              "timestep-deviations": "Time step: against the reference",
              "size-values": "System size: values",
              "size-deviations": "System size: against the largest N",
              "cycles-values": "Cycles: each cycle",
              "cycles-changes": "Cycles: cycle-to-cycle changes",
              "cycles-transient": "Cycles: transient and drift", "energy-balance": "Energy balance"}
    text = "# Validation tables\n\n" + "\n\n".join(
        f"## {titles[name]}\n\n{block(name, body)}" for name, body in blocks.items()) + "\n"
    out.mkdir(parents=True, exist_ok=True)
    (out / "validation.md").write_text(text)
    result = {"production": {"dt": args.dt, "corrections": args.corrections},
              "timestep": timestep, "size": size, "cycles": cycles, "energy_balance": balance,
              "points": points}
    (out / "validation.json").write_text(json.dumps(sweep_table.finite_or_none(result), indent=1, allow_nan=False) + "\n")
    written = [] if args.no_figures else figures(out, timestep, size, cycles)
    if args.fill:
        fill(pathlib.Path(args.fill), blocks)
    if not args.quiet:
        print(text)
        for path in [out / "validation.md", out / "validation.json"] + written:
            print(path)


if __name__ == "__main__":
    main()
