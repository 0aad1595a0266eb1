#!/usr/bin/python3
"""The paper's model without free parameters, against the DEM ensemble (docs/rheology.md).

Usage: rheology_model.py RHEOLOGY_RUNS [--draws K] [--bin GRANRHEO]   (RHEOLOGY_RUNS: runs/rheology)

The paper's eq. (16), S = G gamma_E + eta' sgn(rate) |rate|^p with the elastic strain capped at
gamma_c, takes every parameter from a measurement at phi = 0.67:
  - G: the linear modulus, G' at gamma0 = 1e-5, omega = 1e-2 (amplitude-3d, 8 packings);
  - S_c = G gamma_c, eta' and p: the Herschel-Bulkley fit S = S_c + A rate^n of the steady
    flow curve, rates 1e-5 ... 1e-2 (flow-curves-3d, 3 packings; `granrheo fit --model
    herschel-bulkley`), so eta' = A and p = n; and a second set with the paper's p = 2/5 held
    (`--exponent 0.4`), which is the exponent the paper's model borrows.
Each set drives `granrheo model` through the paper's Fig. 2 protocol (gamma0 = 1, one transient
cycle and two measured, as the DEM sweeps) at omega = 1e-1, 1e-2, 1e-3. The DEM loops are the
ensembles of model-check-3d (1e-1, 8 packings), amplitude-3d (1e-2, 8) and low-frequency-3d
(1e-3, 4). Prints, as Markdown, the parameters and each reading (S_max, G', G'', energy per
cycle) of model and DEM with the deviation. Errors: bootstrap over the packings (the flow
curve's 3 and the modulus's 8 resampled, the model rerun for each draw; K = 100 draws).
"""
import argparse
import csv
import json
import math
import random
import subprocess
import tempfile
from pathlib import Path

PHI = "0.67"
OMEGAS = ("0.1", "0.01", "0.001")
READINGS = ("S_max", "G_storage", "G_loss", "energy_per_cycle")
LABELS = {"S_max": "S_max", "G_storage": "G′", "G_loss": "G″", "energy_per_cycle": "energy/cycle"}


def rows(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def same(a, b):
    return math.isclose(float(a), float(b), rel_tol=1e-9)


def dem_ensembles(root):
    """{omega: {reading: [per-packing values]}} of the DEM at phi = 0.67, gamma0 = 1."""
    sources = {"0.1": ("model-check-3d", None), "0.01": ("amplitude-3d", "1"),
               "0.001": ("low-frequency-3d", "1")}
    out = {}
    for omega, (sweep, gamma0) in sources.items():
        values = {r: [] for r in READINGS}
        for row in rows(root / sweep / "sweep.csv"):
            if row["status"] != "done" or ("system.phi" in row and not same(row["system.phi"], PHI)):
                continue
            if gamma0 is not None and not same(row["shear.gamma0"], gamma0):
                continue
            if "shear.omega" in row and not same(row["shear.omega"], omega):
                continue
            for r in READINGS:
                values[r].append(float(row[r]))
        out[omega] = values
    return out


def linear_moduli(root):
    """{seed: G'} at phi = 0.67 and the sweep's smallest gamma0 (1e-5)."""
    return {row["seed"]: float(row["G_storage"]) for row in rows(root / "amplitude-3d" / "sweep.csv")
            if row["status"] == "done" and same(row["system.phi"], PHI)
            and same(row["shear.gamma0"], "1e-5")}


def flow_points(root):
    """{seed: [point directories]} at phi = 0.67, rates up to 1e-2."""
    points = {}
    for row in rows(root / "flow-curves-3d" / "points.csv"):
        if same(row["system.phi"], PHI) and float(row["shear.rate"]) <= 0.01 * (1 + 1e-9):
            points.setdefault(row["seed"], []).append(root / "flow-curves-3d" / row["dir"])
    return points


def herschel_bulkley(binary, dirs, exponent, scratch):
    out = scratch / "hb.json"
    command = [binary, "fit", "--quiet", "--model", "herschel-bulkley", "--out", str(out)]
    if exponent is not None:
        command += ["--exponent", str(exponent)]
    subprocess.run(command + [str(d) for d in dirs], check=True)
    with open(out) as handle:
        return {p["name"]: p["value"] for p in json.load(handle)["parameters"]}


def model_readings(binary, parameters, omega, scratch):
    out = scratch / f"model-{omega}"
    subprocess.run([binary, "model", "--quiet", "--model", "otsuki-hayakawa", "--out", str(out),
                    "--set", f"model.G={parameters['G']!r}",
                    "--set", f"model.eta_prime={parameters['eta_prime']!r}",
                    "--set", f"model.gamma_c={parameters['gamma_c']!r}",
                    "--set", f"model.p={parameters['p']!r}",
                    "--set", "shear.gamma0=1.0", "--set", f"shear.omega={omega}",
                    "--set", "shear.cycles=3.0", "--set", "shear.transient_cycles=1.0"],
                   check=True)
    with open(out / "summary.json") as handle:
        analysis = json.load(handle)["analysis"]["ensemble"]
    measured = [float(r["S"]) for r in rows(out / "timeseries.csv") if r["transient"] == "0"]
    return {"S_max": max(measured), "G_storage": analysis["G_storage"],
            "G_loss": analysis["G_loss"], "energy_per_cycle": analysis["energy_per_cycle"]}


def model_parameters(binary, moduli, points, exponent, scratch):
    g = sum(moduli) / len(moduli)
    hb = herschel_bulkley(binary, points, exponent, scratch)
    return {"G": g, "eta_prime": hb["A"], "gamma_c": hb["S_c"] / g, "p": hb["n"], "S_c": hb["S_c"]}


def predict(binary, moduli, points, exponent, scratch):
    parameters = model_parameters(binary, moduli, points, exponent, scratch)
    return parameters, {w: model_readings(binary, parameters, w, scratch) for w in OMEGAS}


def mean_sem(values):
    n = len(values)
    mean = sum(values) / n
    sem = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1) / n) if n > 1 else math.nan
    return mean, sem


def sd(values):
    mean = sum(values) / len(values)
    return math.sqrt(sum((v - mean) ** 2 for v in values) / (len(values) - 1))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("root", type=Path)
    parser.add_argument("--draws", type=int, default=100)
    parser.add_argument("--bin", default="build/release/src/cli/granrheo")
    args = parser.parse_args()
    dem = dem_ensembles(args.root)
    moduli = linear_moduli(args.root)
    points = flow_points(args.root)
    rng = random.Random(1)
    seeds_g, seeds_flow = sorted(moduli), sorted(points)
    with tempfile.TemporaryDirectory() as tmp:
        scratch = Path(tmp)
        for exponent, title in ((None, "p and η′ from the Herschel–Bulkley fit"),
                                (0.4, "the paper's p = 2/5 held, η′ and S_c fitted with it")):
            parameters, readings = predict(
                args.bin, list(moduli.values()), [d for s in seeds_flow for d in points[s]],
                exponent, scratch)
            draws_p, draws_r = [], []
            for _ in range(args.draws):
                g = [moduli[rng.choice(seeds_g)] for _ in seeds_g]
                flow = [d for _ in seeds_flow for d in points[rng.choice(seeds_flow)]]
                p, r = predict(args.bin, g, flow, exponent, scratch)
                draws_p.append(p)
                draws_r.append(r)
            print(f"\n**{title}**\n")
            print("| parameter | value |\n|---|---|")
            for name in ("G", "S_c", "gamma_c", "eta_prime", "p"):
                spread = sd([p[name] for p in draws_p])
                print(f"| {name} | {parameters[name]:.4g} ± {spread:.2g} |")
            print("\n| ω | reading | model | DEM (packings) | model / DEM − 1 |")
            print("|---|---|---|---|---|")
            for omega in OMEGAS:
                for reading in READINGS:
                    model = readings[omega][reading]
                    spread = sd([r[omega][reading] for r in draws_r])
                    values = dem[omega][reading]
                    mean, sem = mean_sem(values)
                    ratio = model / mean - 1
                    # The ratio's error from both: the model's bootstrap spread and the DEM's s.e.
                    error = abs(model / mean) * math.hypot(spread / model, sem / mean)
                    print(f"| {float(omega):g} | {LABELS[reading]} | {model:.4g} ± {spread:.2g} | "
                          f"{mean:.4g} ± {sem:.2g} ({len(values)}) | {100 * ratio:+.1f}% ± "
                          f"{100 * error:.1f}% |")


if __name__ == "__main__":
    main()
