#!/usr/bin/python3
"""Jamming rheology from sweeps: linear modulus, softening strain and the flow-curve scaling.

  rheology_fit.py amplitude DIR... [--low LOW_FREQUENCY_DIR]
      Oscillatory sweeps over system.phi and shear.gamma0 at one omega, merged
      (studies/rheology/amplitude-3d.toml and linear-3d.toml), and optionally the same
      densities at a lower omega (low-frequency-3d.toml). Per phi, the linear
      modulus G'_lin = G' at the smallest gamma0 (checked linear: I3/I1 < 1e-3), the fit
      G'_lin = A (phi - phi_J)^nu (O'Hern, Silbert, Liu & Nagel, PRE 68, 011306 (2003): nu = 1/2
      for linear springs), the softening strain gamma* at which G'(gamma0) falls to half of
      G'_lin (log-log interpolation) and the fit gamma* = C (phi - phi_J)^mu (Otsuki & Hayakawa,
      PRE 90, 042202 (2014): mu = 1). With the second sweep: G' and G'' at the lower omega
      against the first, point by point (paired over the packings), for the quasistatic limit
      and the residual loss modulus (Otsuki & Hayakawa, arXiv:2101.07473).

  rheology_fit.py flow FLOW_DIR
      Steady-shear sweeps over system.phi and shear.rate (studies/rheology/flow-curves-3d.toml).
      The paper's scaling, its eqs. (11)-(14): S = |dphi|^y_phi F(rate / |dphi|^(y_phi/y_gamma)),
      collapsed with its y_phi = 1, y_gamma = 2/5 and with both fitted (a collapse cost
      minimised, errors by bootstrap over the packings); the local exponent d ln S / d ln rate
      near phi_J (the paper: y_gamma = 2/5); the yield stress S_c(dphi) above phi_J from
      Herschel-Bulkley fits (the paper: S_c ~ dphi^y_phi); the Bagnold regime S ~ rate^2 below
      phi_J and the divergence of its coefficient, S / rate^2 ~ (phi_J - phi)^-beta (the paper's
      exponents give beta = 2 y_phi / y_gamma - y_phi = 4; Vagberg, Olsson & Teitel,
      PRE 93, 052902 (2016) report beta = 5.0 +- 0.4 for inertial soft disks in 2D).

phi_J (--phi-j, with --phi-j-stderr) is docs/jamming.md's, drawn from a normal distribution in
each bootstrap resampling, so that its uncertainty enters every exponent. All errors are bootstrap
standard errors over the packings (the seeds at each combination resampled with replacement,
--bootstrap times). Each writes DIR/rheology-<kind>.json, DIR/rheology-<kind>.md (the tables as
docs/rheology.md shows them) and DIR/rheology-<kind>.png.
"""

import argparse
import json
import math
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import sweep_table  # noqa: E402  (the one reader of a collected sweep)

PHI_J, PHI_J_STDERR = 0.6420, 0.0004  # docs/jamming.md, 3D, N = 4000, 8 packings per phi


def fail(message):
    print(f"rheology_fit.py: error: {message}", file=sys.stderr)
    sys.exit(2)


def read_points(roots, keys, values):
    """{(key values...): {seed: {value: float}}} of the done points of collected sweeps (the
    later sweep's point where two hold the same combination and seed)."""
    table = {}
    for root in roots:
        rows = sweep_table.done_points(root)
        missing = [k for k in keys + values if rows and k not in rows[0]]
        if missing:
            fail(f"{root}/sweep.csv has no column {', '.join(missing)}")
        for row in rows:
            key = tuple(sweep_table.number(row[k]) for k in keys)
            table.setdefault(key, {})[int(row["seed"])] = {
                v: sweep_table.number(row[v]) for v in values}
    return table


def mean_sem(samples):
    mean, sem, _ = sweep_table.mean_sem(samples)
    return mean, sem


def power_law(x, y):
    """Exponent and prefactor of y = c x^p by least squares in log-log (finite, positive)."""
    x, y = np.asarray(x), np.asarray(y)
    keep = (x > 0) & (y > 0) & np.isfinite(x) & np.isfinite(y)
    if keep.sum() < 2:
        return math.nan, math.nan
    p, log_c = np.polyfit(np.log(x[keep]), np.log(y[keep]), 1)
    return float(p), float(math.exp(log_c))


def bootstrap(estimate, table, draws, rng, phi_j, phi_j_stderr):
    """Standard errors of estimate(table, phi_J) over resampled seeds and phi_J."""
    results = []
    for _ in range(draws):
        resampled = {}
        for key, by_seed in table.items():
            seeds = list(by_seed)
            picks = rng.integers(0, len(seeds), len(seeds))
            resampled[key] = {k: by_seed[seeds[p]] for k, p in enumerate(picks)}
        results.append(estimate(resampled, rng.normal(phi_j, phi_j_stderr)))
    errors = {}
    for name in results[0]:
        values = np.array([r[name] for r in results if math.isfinite(r[name])])
        errors[name] = float(values.std(ddof=1)) if len(values) > 1 else math.nan
    return errors


def sigma_text(value, reference, stderr):
    """The deviation of value from reference, in units of stderr."""
    if not (math.isfinite(stderr) and stderr > 0):
        return f"{value - reference:+.3g}"
    return f"{value - reference:+.3g}, {abs(value - reference) / stderr:.1f}σ"


# --- amplitude sweeps --------------------------------------------------------------------------

AMPLITUDE_VALUES = ["G_storage", "G_loss", "I3_I1"]


def curves(table):
    """{phi: (gamma0s, mean G', mean G'', mean I3/I1)} over the seeds of each point."""
    out = {}
    for phi in sorted({k[1] for k in table}):
        gammas = sorted(k[0] for k in table if k[1] == phi)
        means = [[np.nanmean([s[v] for s in table[(g, phi)].values()]) for g in gammas]
                 for v in AMPLITUDE_VALUES]
        out[phi] = (np.array(gammas), *[np.array(m) for m in means])
    return out


def softening_strain(gammas, storage, linear):
    """gamma0 at which G' first falls to linear / 2, interpolated in log-log."""
    for k in range(1, len(gammas)):
        if storage[k] < 0.5 * linear <= storage[k - 1]:
            x0, x1 = math.log(gammas[k - 1]), math.log(gammas[k])
            y0, y1 = math.log(storage[k - 1]), math.log(storage[k])
            return math.exp(x0 + (math.log(0.5 * linear) - y0) * (x1 - x0) / (y1 - y0))
    return math.nan


def amplitude_estimate(table, phi_j):
    result = {}
    shapes = curves(table)
    phis = np.array(sorted(shapes))
    linear = np.array([shapes[phi][1][0] for phi in phis])
    stars = np.array([softening_strain(shapes[phi][0], shapes[phi][1], shapes[phi][1][0])
                      for phi in phis])
    above = phis > phi_j
    result["nu"], result["A"] = power_law(phis[above] - phi_j, linear[above])
    result["mu"], result["C"] = power_law(phis[above] - phi_j, stars[above])
    for phi, g, s in zip(phis, linear, stars):
        result[f"G_lin@{phi}"] = float(g)
        result[f"gamma_star@{phi}"] = float(s)
    return result


def amplitude(args, rng):
    root = pathlib.Path(args.dirs[0])
    omega_high = read_omega(root)
    for other in args.dirs[1:]:
        if read_omega(pathlib.Path(other)) != omega_high:
            fail(f"{other}: another omega than {root}'s {omega_high:g}; give it as --low")
    table = read_points(args.dirs, ["shear.gamma0", "system.phi"], AMPLITUDE_VALUES)
    if not table:
        fail(f"{root}: no point is done")
    result = amplitude_estimate(table, args.phi_j)
    errors = bootstrap(amplitude_estimate, table, args.bootstrap, rng, args.phi_j,
                       args.phi_j_stderr)
    shapes = curves(table)
    lines = ["| φ | Δφ | packings | G′_lin (γ0 = {:g}) | I3/I1 there | γ* (G′ = G′_lin / 2) |".format(
        min(k[0] for k in table)), "|---|---|---|---|---|---|"]
    for phi in sorted(shapes):
        seeds = len(table[(shapes[phi][0][0], phi)])
        lines.append(
            f"| {phi:g} | {phi - args.phi_j:.4f} | {seeds} | {result[f'G_lin@{phi}']:.4g} ± "
            f"{errors[f'G_lin@{phi}']:.2g} | {shapes[phi][3][0]:.1e} | "
            f"{result[f'gamma_star@{phi}']:.3g} ± {errors[f'gamma_star@{phi}']:.2g} |")
    lines += ["", "| exponent | granrheo | expected | deviation |", "|---|---|---|---|",
              f"| ν, G′_lin ∝ Δφ^ν | {result['nu']:.3f} ± {errors['nu']:.3f} | 1/2 (O'Hern et al. "
              f"2003) | {sigma_text(result['nu'], 0.5, errors['nu'])} |",
              f"| μ, γ* ∝ Δφ^μ | {result['mu']:.3f} ± {errors['mu']:.3f} | 1 (Otsuki & Hayakawa "
              f"2014) | {sigma_text(result['mu'], 1.0, errors['mu'])} |"]
    low = None
    if args.low:
        low_root = pathlib.Path(args.low)
        low = read_points([low_root], ["shear.gamma0", "system.phi"], AMPLITUDE_VALUES)
        omega_low = read_omega(low_root)
        lines += ["", f"Against ω = {omega_high:g}, at ω = {omega_low:g} (the same packings: "
                  "ratios per packing, then their mean ± s.e.):", "",
                  "| φ | γ0 | G′(ω_low) / G′(ω_high) | G″(ω_low) / G″(ω_high) | "
                  "G″(ω_low) / ω_low |", "|---|---|---|---|---|"]
        result["low_frequency"] = []
        for key in sorted(low, key=lambda k: (k[1], k[0])):
            if key not in table:
                continue
            seeds = sorted(set(low[key]) & set(table[key]))
            storage = mean_sem([low[key][s]["G_storage"] / table[key][s]["G_storage"]
                                for s in seeds])
            loss = mean_sem([low[key][s]["G_loss"] / table[key][s]["G_loss"] for s in seeds])
            viscosity = mean_sem([low[key][s]["G_loss"] / omega_low for s in seeds])
            result["low_frequency"].append({"phi": key[1], "gamma0": key[0],
                                            "storage_ratio": storage, "loss_ratio": loss,
                                            "loss_over_omega": viscosity,
                                            "packings": len(seeds)})
            lines.append(f"| {key[1]:g} | {key[0]:g} | {storage[0]:.3f} ± {storage[1]:.2g} | "
                         f"{loss[0]:.3f} ± {loss[1]:.2g} | {viscosity[0]:.3g} ± "
                         f"{viscosity[1]:.2g} |")
    result["stderr"] = errors
    result["phi_J"], result["phi_J_stderr"] = args.phi_j, args.phi_j_stderr
    finish(root, "amplitude", result, lines, args,
           lambda figure: draw_amplitude(figure, table, shapes, result, args.phi_j))


def read_omega(root):
    description = json.loads((root / "sweep.json").read_text())
    for line in description.get("base_config", "").splitlines():
        if line.strip().startswith("omega ="):
            return float(line.split("=")[1])
    fail(f"{root}/sweep.json: no shear.omega")


def draw_amplitude(figure, table, shapes, result, phi_j):
    left, middle, right = figure.subplots(1, 3)
    for phi in sorted(shapes):
        gammas = shapes[phi][0]
        for axis, column in ((left, "G_storage"), (middle, "G_loss")):
            stats = [mean_sem([s[column] for s in table[(g, phi)].values()]) for g in gammas]
            axis.errorbar(gammas, [m for m, _ in stats], yerr=[e for _, e in stats], fmt="o-",
                          markersize=3, capsize=2, label=f"φ = {phi:g}")
    for axis, label in ((left, "$G'$"), (middle, "$G''$")):
        axis.set_xscale("log")
        axis.set_yscale("log")
        axis.set_xlabel(r"$\gamma_0$")
        axis.set_ylabel(label)
    left.legend(fontsize="x-small")
    phis = np.array([phi for phi in sorted(shapes) if phi > phi_j])
    dphi = phis - phi_j
    right.loglog(dphi, [result[f"G_lin@{phi}"] for phi in phis], "o", label=r"$G'_{lin}$")
    right.loglog(dphi, [result[f"gamma_star@{phi}"] for phi in phis], "s", label=r"$\gamma^*$")
    grid = np.geomspace(dphi.min(), dphi.max(), 20)
    right.loglog(grid, result["A"] * grid ** result["nu"], "-",
                 label=rf"$\nu = {result['nu']:.2f}$")
    right.loglog(grid, result["C"] * grid ** result["mu"], "--",
                 label=rf"$\mu = {result['mu']:.2f}$")
    right.set_xlabel(r"$\phi - \phi_J$")
    right.legend(fontsize="x-small")


# --- flow curves -------------------------------------------------------------------------------

def flow_means(table):
    """{phi: (rates, mean S)} over the seeds."""
    out = {}
    for phi in sorted({k[1] for k in table}):
        rates = sorted(k[0] for k in table if k[1] == phi)
        out[phi] = (np.array(rates),
                    np.array([np.nanmean([s["S_mean"] for s in table[(r, phi)].values()])
                              for r in rates]))
    return out


def collapse_cost(means, phi_j, y_phi, y_gamma):
    """Mean squared spread in ln(S / |dphi|^y_phi) between the curves of different phi on the
    same side of phi_J, at the same scaled rate (each point against the linear interpolation in
    log-log of every other curve of its branch that covers its abscissa)."""
    branches = {+1: [], -1: []}
    for phi, (rates, s) in means.items():
        dphi = phi - phi_j
        if abs(dphi) < 1e-9 or np.any(s <= 0):
            continue
        x = np.log(rates) - (y_phi / y_gamma) * math.log(abs(dphi))
        y = np.log(s) - y_phi * math.log(abs(dphi))
        branches[1 if dphi > 0 else -1].append((x, y))
    total, count = 0.0, 0
    for curves_of_branch in branches.values():
        for a, (xa, ya) in enumerate(curves_of_branch):
            for b, (xb, yb) in enumerate(curves_of_branch):
                if a == b:
                    continue
                inside = (xa >= xb.min()) & (xa <= xb.max())
                if inside.any():
                    total += float(np.sum((ya[inside] - np.interp(xa[inside], xb, yb)) ** 2))
                    count += int(inside.sum())
    return total / count if count else math.nan


def fit_collapse(means, phi_j):
    best = None
    for y_phi in np.linspace(0.5, 2.0, 61):
        for y_gamma in np.linspace(0.2, 0.8, 61):
            cost = collapse_cost(means, phi_j, y_phi, y_gamma)
            if math.isfinite(cost) and (best is None or cost < best[2]):
                best = (y_phi, y_gamma, cost)
    # refine around the grid's best
    y_phi0, y_gamma0, _ = best
    for y_phi in np.linspace(y_phi0 - 0.025, y_phi0 + 0.025, 11):
        for y_gamma in np.linspace(y_gamma0 - 0.01, y_gamma0 + 0.01, 11):
            cost = collapse_cost(means, phi_j, y_phi, y_gamma)
            if math.isfinite(cost) and cost < best[2]:
                best = (y_phi, y_gamma, cost)
    return best


def herschel_bulkley(rates, s):
    """S = S_c + A rate^n: S_c, A, n by a scan of n with linear least squares at each."""
    best = None
    for n in np.linspace(0.1, 1.5, 141):
        X = np.vstack([np.ones_like(rates), rates ** n]).T
        coefficients, *_ = np.linalg.lstsq(X / s[:, None], np.ones_like(s), rcond=None)
        residual = float(np.sum((X @ coefficients / s - 1.0) ** 2))  # relative residuals
        if best is None or residual < best[3]:
            best = (float(coefficients[0]), float(coefficients[1]), float(n), residual)
    return best


def flow_estimate(table, phi_j, max_rate_yield=1e-2, critical_rates=(1e-4, 1e-1), bagnold=3):
    result = {}
    means = flow_means(table)
    y_phi, y_gamma, cost = fit_collapse(means, phi_j)
    result["y_phi"], result["y_gamma"], result["collapse_cost"] = y_phi, y_gamma, cost
    result["collapse_cost_paper"] = collapse_cost(means, phi_j, 1.0, 0.4)
    nearest = min(means, key=lambda phi: abs(phi - phi_j))
    rates, s = means[nearest]
    window = (rates >= critical_rates[0]) & (rates <= critical_rates[1])
    result["critical_exponent"], _ = power_law(rates[window], s[window])
    above, below = [], []
    for phi, (rates, s) in means.items():
        if phi > phi_j:
            keep = rates <= max_rate_yield
            s_c, _, n, _ = herschel_bulkley(rates[keep], s[keep])
            result[f"S_c@{phi}"], result[f"n@{phi}"] = s_c, n
            above.append((phi - phi_j, s_c))
        elif phi < phi_j:
            slope, _ = power_law(rates[:bagnold], s[:bagnold])
            result[f"bagnold_slope@{phi}"] = slope
            result[f"B@{phi}"] = float(s[0] / rates[0] ** 2)
            below.append((phi_j - phi, s[0] / rates[0] ** 2))
    result["yield_exponent"], _ = power_law(*zip(*above)) if len(above) > 1 else (math.nan, 0)
    exponent, _ = power_law(*zip(*below)) if len(below) > 1 else (math.nan, 0)
    result["beta"] = -exponent
    return result


def flow(args, rng):
    root = pathlib.Path(args.dirs[0])
    table = read_points(args.dirs, ["shear.rate", "system.phi"], ["S_mean"])
    if not table:
        fail(f"{root}: no point is done")
    result = flow_estimate(table, args.phi_j)
    errors = bootstrap(flow_estimate, table, args.bootstrap, rng, args.phi_j, args.phi_j_stderr)
    means = flow_means(table)
    nearest = min(means, key=lambda phi: abs(phi - args.phi_j))
    lines = ["| exponent | granrheo | the paper / literature | deviation |", "|---|---|---|---|",
             f"| y_φ (collapse) | {result['y_phi']:.3f} ± {errors['y_phi']:.3f} | 1 | "
             f"{sigma_text(result['y_phi'], 1.0, errors['y_phi'])} |",
             f"| y_γ (collapse) | {result['y_gamma']:.3f} ± {errors['y_gamma']:.3f} | 2/5 | "
             f"{sigma_text(result['y_gamma'], 0.4, errors['y_gamma'])} |",
             f"| d ln S / d ln γ̇ at φ = {nearest:g}, γ̇ = 1e-4 … 1e-1 | "
             f"{result['critical_exponent']:.3f} ± {errors['critical_exponent']:.3f} | 2/5 | "
             f"{sigma_text(result['critical_exponent'], 0.4, errors['critical_exponent'])} |",
             f"| S_c ∝ Δφ^a (Herschel–Bulkley S_c above φ_J) | {result['yield_exponent']:.3f} ± "
             f"{errors['yield_exponent']:.3f} | y_φ = 1 | "
             f"{sigma_text(result['yield_exponent'], 1.0, errors['yield_exponent'])} |",
             f"| β, S/γ̇² ∝ (φ_J − φ)^−β at the lowest rate | {result['beta']:.2f} ± "
             f"{errors['beta']:.2f} | 4 (the paper's exponents); 5.0 ± 0.4 (Vågberg et al., "
             f"2D) | {sigma_text(result['beta'], 4.0, errors['beta'])} against 4 |",
             "", f"Collapse cost (mean squared spread of ln S/|Δφ|^y_φ): fitted "
             f"{result['collapse_cost']:.3g}, the paper's exponents "
             f"{result['collapse_cost_paper']:.3g}.", "",
             "| φ | Δφ | S_c (HB, γ̇ ≤ 1e-2) | HB n | low-rate slope | S/γ̇² at the lowest γ̇ |",
             "|---|---|---|---|---|---|"]
    for phi in sorted(means):
        if phi > args.phi_j:
            lines.append(f"| {phi:g} | {phi - args.phi_j:+.4f} | {result[f'S_c@{phi}']:.3g} ± "
                         f"{errors[f'S_c@{phi}']:.2g} | {result[f'n@{phi}']:.2f} ± "
                         f"{errors[f'n@{phi}']:.2f} | | |")
        elif phi < args.phi_j:
            lines.append(f"| {phi:g} | {phi - args.phi_j:+.4f} | | | "
                         f"{result[f'bagnold_slope@{phi}']:.2f} ± "
                         f"{errors[f'bagnold_slope@{phi}']:.2f} | {result[f'B@{phi}']:.3g} ± "
                         f"{errors[f'B@{phi}']:.2g} |")
    result["stderr"] = errors
    result["phi_J"], result["phi_J_stderr"] = args.phi_j, args.phi_j_stderr
    finish(root, "flow", result, lines, args,
           lambda figure: draw_flow(figure, table, means, result, args.phi_j))


def draw_flow(figure, table, means, result, phi_j):
    raw, paper, fitted = figure.subplots(1, 3)
    for phi, (rates, s) in means.items():
        stats = [mean_sem([p["S_mean"] for p in table[(r, phi)].values()]) for r in rates]
        sem = np.array([e for _, e in stats])
        raw.errorbar(rates, s, yerr=sem, fmt="o-", markersize=3, capsize=2, label=f"φ = {phi:g}")
        dphi = phi - phi_j
        for axis, (y_phi, y_gamma) in ((paper, (1.0, 0.4)),
                                       (fitted, (result["y_phi"], result["y_gamma"]))):
            scale = abs(dphi) ** y_phi
            axis.plot(rates / abs(dphi) ** (y_phi / y_gamma), s / scale,
                      "o-" if dphi > 0 else "s--", markersize=3)
    raw.set_xlabel(r"$\dot\gamma$")
    raw.set_ylabel("$S$")
    raw.legend(fontsize="x-small")
    for axis, title in ((raw, "flow curves"), (paper, r"$y_\phi = 1,\ y_\gamma = 2/5$"),
                        (fitted, rf"$y_\phi = {result['y_phi']:.2f},\ "
                                 rf"y_\gamma = {result['y_gamma']:.2f}$")):
        axis.set_xscale("log")
        axis.set_yscale("log")
        axis.set_title(title, fontsize="small")
    for axis in (paper, fitted):
        axis.set_xlabel(r"$\dot\gamma / |\Delta\phi|^{y_\phi / y_\gamma}$")
        axis.set_ylabel(r"$S / |\Delta\phi|^{y_\phi}$")


def finish(root, kind, result, lines, args, draw):
    (root / f"rheology-{kind}.json").write_text(json.dumps(result, indent=2) + "\n")
    (root / f"rheology-{kind}.md").write_text("\n".join(lines) + "\n")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    figure = plt.figure(figsize=(12, 3.8), constrained_layout=True)
    draw(figure)
    figure.savefig(root / f"rheology-{kind}.png", dpi=120)
    if not args.quiet:
        print("\n".join(lines))
        print(root / f"rheology-{kind}.png")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("kind", choices=["amplitude", "flow"])
    parser.add_argument("dirs", metavar="DIR", nargs="+", help="collected granrheo sweep dirs")
    parser.add_argument("--low", metavar="DIR",
                        help="amplitude: a sweep of the same points at a lower omega")
    parser.add_argument("--phi-j", type=float, default=PHI_J)
    parser.add_argument("--phi-j-stderr", type=float, default=PHI_J_STDERR)
    parser.add_argument("--bootstrap", type=int, default=200)
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(1)
    (amplitude if args.kind == "amplitude" else flow)(args, rng)


if __name__ == "__main__":
    main()
