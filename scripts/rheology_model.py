#!/usr/bin/python3
"""The paper's model without free parameters, against the DEM ensemble (docs/rheology.md).

Usage: rheology_model.py RHEOLOGY_RUNS [--dimension 3|2] [--draws K] [--bin GRANRHEO]
       (RHEOLOGY_RUNS: runs/rheology)

The paper's eq. (16), S = G gamma_E + eta' sgn(rate) |rate|^p with the elastic strain capped at
gamma_c, takes every parameter from a measurement at the paper's density (phi = 0.67 in 3D,
0.87 in 2D, the sweeps of studies/rheology/ with the suffix -3d or -2d):
  - G: the linear modulus, G' at gamma0 = 1e-5, omega = 1e-2 (amplitude-<d>d, 8 packings);
  - S_c = G gamma_c, eta' and p: the Herschel-Bulkley fit S = S_c + A rate^n of the steady
    flow curve, rates 1e-5 ... 1e-2 (flow-curves-<d>d, 3 packings; `granrheo fit --model
    herschel-bulkley`), so eta' = A and p = n; and a second set with the paper's p = 2/5 held
    (`--exponent 0.4`), which is the exponent the paper's model borrows.
Each set drives `granrheo model` through the paper's Fig. 2 protocol (gamma0 = 1, one transient
cycle and the DEM sweep's measured cycles) at omega = 1e-1, 1e-2, 1e-3. The DEM loops are the
ensembles of model-check-<d>d (1e-1, 8 packings, two measured cycles), amplitude-<d>d (1e-2, 8,
two) and low-frequency-<d>d (1e-3, 4, one). Prints, as Markdown, the parameters and the first
harmonic's readings (G', G'', |G*| = the loop's amplitude at gamma0 = 1) of model and DEM with
the deviation; the energy per cycle is pi gamma0^2 G'' in both. The loop's largest stress is
left out: the DEM's is the maximum of one packing's noisy signal, biased upwards, the model's
is not. Errors: bootstrap over the packings, K = 100 draws; each draw resamples the flow
curve's 3 packings, the modulus's 8 and each DEM ensemble, reruns the model and takes the
ratio, with the same draws for both parameter sets. The ensembles share their packings, so the
draws are not independent of each other as assumed, and 3 packings give only 10 distinct
resamples: the spreads are approximate.
"""
import argparse
import json
import math
import random
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import sweep_table  # noqa: E402  (the one reader of a collected sweep)

PHI = {3: "0.67", 2: "0.87"}  # the paper's density, and its 2D counterpart (docs/physics.md)
OMEGAS = ("0.1", "0.01", "0.001")
CYCLES = {"0.1": "3.0", "0.01": "3.0", "0.001": "2.0"}  # the DEM sweeps', one transient
READINGS = ("G_storage", "G_loss", "G_abs")
LABELS = {"G_storage": "G′", "G_loss": "G″", "G_abs": "|G*|"}
EXPECTED = {"0.1": 8, "0.01": 8, "0.001": 4}  # DEM packings per omega


def same(a, b):
    return math.isclose(float(a), float(b), rel_tol=1e-9)


def sweep_rows(root, sweep, dimension):
    """sweep.csv's rows (each with its point's "dir"), the sweep checked to be of the dimension
    asked for."""
    found = sweep_table.dimension(root / sweep)
    if found != dimension:
        raise SystemExit(f"rheology_model.py: {sweep}: a {found}D sweep, expected {dimension}D")
    return sweep_table.read_points(root / sweep)


def dem_ensembles(root, dimension):
    """{omega: {seed: {reading: value}}} of the DEM at the paper's density, gamma0 = 1."""
    phi, d = PHI[dimension], f"{dimension}d"
    sources = {"0.1": (f"model-check-{d}", {"shear.omega": "0.1"}),
               "0.01": (f"amplitude-{d}", {"system.phi": phi, "shear.gamma0": "1"}),
               "0.001": (f"low-frequency-{d}", {"system.phi": phi, "shear.gamma0": "1"})}
    check = sweep_table.base_config(root / sources["0.1"][0])["system"]["phi"]
    if not same(check, phi):  # phi is not an axis of model-check-<d>d: its base sets it
        raise SystemExit(f"rheology_model.py: {sources['0.1'][0]}: phi = {check}, expected {phi}")
    out = {}
    for omega, (sweep, keys) in sources.items():
        packings = {}
        for row in sweep_rows(root, sweep, dimension):
            if row["status"] == "done" and all(same(row[k], v) for k, v in keys.items()):
                g_storage, g_loss = float(row["G_storage"]), float(row["G_loss"])
                packings[row["seed"]] = {"G_storage": g_storage, "G_loss": g_loss,
                                         "G_abs": math.hypot(g_storage, g_loss)}
        if len(packings) != EXPECTED[omega]:
            raise SystemExit(f"rheology_model.py: {sweep}: {len(packings)} packings at "
                             f"omega = {omega}, expected {EXPECTED[omega]}")
        out[omega] = packings
    return out


def linear_moduli(root, dimension):
    """{seed: G'} at the paper's density and the sweep's smallest gamma0 (1e-5)."""
    sweep = f"amplitude-{dimension}d"
    moduli = {row["seed"]: float(row["G_storage"])
              for row in sweep_rows(root, sweep, dimension)
              if row["status"] == "done" and same(row["system.phi"], PHI[dimension])
              and same(row["shear.gamma0"], "1e-5")}
    if len(moduli) != 8:
        raise SystemExit(f"rheology_model.py: {sweep}: {len(moduli)} linear moduli, expected 8")
    return moduli


def flow_points(root, dimension):
    """{seed: [point directories]} at the paper's density, rates up to 1e-2, all done."""
    sweep = f"flow-curves-{dimension}d"
    points = {}
    for row in sweep_rows(root, sweep, dimension):
        if (row["status"] == "done" and same(row["system.phi"], PHI[dimension])
                and float(row["shear.rate"]) <= 0.01 * (1 + 1e-9)):
            points.setdefault(row["seed"], []).append(row["dir"])
    if sorted(len(p) for p in points.values()) != [7, 7, 7]:
        raise SystemExit(f"rheology_model.py: {sweep}: expected 7 done rates of 3 packings")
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
                    "--set", f"shear.cycles={CYCLES[omega]}", "--set", "shear.transient_cycles=1.0"],
                   check=True)
    with open(out / "summary.json") as handle:
        analysis = json.load(handle)["analysis"]["ensemble"]
    return {r: analysis[r] for r in READINGS}


def model_parameters(binary, moduli, points, exponent, scratch):
    g = sum(moduli) / len(moduli)
    hb = herschel_bulkley(binary, points, exponent, scratch)
    return {"G": g, "eta_prime": hb["A"], "gamma_c": hb["S_c"] / g, "p": hb["n"], "S_c": hb["S_c"]}


def predict(binary, moduli, points, exponent, scratch):
    parameters = model_parameters(binary, moduli, points, exponent, scratch)
    return parameters, {w: model_readings(binary, parameters, w, scratch) for w in OMEGAS}


def mean(values):
    return sum(values) / len(values)


def mean_sem(values):
    n = len(values)
    sem = math.sqrt(sum((v - mean(values)) ** 2 for v in values) / (n - 1) / n)
    return mean(values), sem


def sd(values):
    return math.sqrt(sum((v - mean(values)) ** 2 for v in values) / (len(values) - 1))


def resample(rng, seeds):
    return [rng.choice(seeds) for _ in seeds]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("root", type=Path)
    parser.add_argument("--dimension", type=int, choices=(3, 2), default=3)
    parser.add_argument("--draws", type=int, default=100)
    parser.add_argument("--bin", default="build/release/src/cli/granrheo")
    args = parser.parse_args()
    dem = dem_ensembles(args.root, args.dimension)
    moduli = linear_moduli(args.root, args.dimension)
    points = flow_points(args.root, args.dimension)
    seeds_g, seeds_flow = sorted(moduli), sorted(points)
    with tempfile.TemporaryDirectory() as tmp:
        scratch = Path(tmp)
        for exponent, title in ((None, "p and η′ from the Herschel–Bulkley fit"),
                                (0.4, "the paper's p = 2/5 held, η′ and S_c fitted with it")):
            parameters, readings = predict(
                args.bin, list(moduli.values()), [d for s in seeds_flow for d in points[s]],
                exponent, scratch)
            rng = random.Random(1)  # the same draws for both sets
            draws_p, draws_ratio = [], []
            for _ in range(args.draws):
                g = [moduli[s] for s in resample(rng, seeds_g)]
                flow = [d for s in resample(rng, seeds_flow) for d in points[s]]
                p, r = predict(args.bin, g, flow, exponent, scratch)
                ratio = {}
                for omega in OMEGAS:
                    seeds = resample(rng, sorted(dem[omega]))
                    for reading in READINGS:
                        dem_mean = mean([dem[omega][s][reading] for s in seeds])
                        ratio[omega, reading] = r[omega][reading] / dem_mean
                draws_p.append(p)
                draws_ratio.append(ratio)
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
                    dem_mean, dem_sem = mean_sem([v[reading] for v in dem[omega].values()])
                    spread = sd([d[omega, reading] for d in draws_ratio])
                    print(f"| {float(omega):g} | {LABELS[reading]} | {model:.4g} | "
                          f"{dem_mean:.4g} ± {dem_sem:.2g} ({len(dem[omega])}) | "
                          f"{100 * (model / dem_mean - 1):+.1f}% ± {100 * spread:.1f}% |")


if __name__ == "__main__":
    main()
