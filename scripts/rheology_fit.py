#!/usr/bin/python3
"""Jamming rheology from sweeps: linear modulus, softening strain and the flow-curve scaling.

  rheology_fit.py amplitude DIR... [--low LOW_FREQUENCY_DIR]
      Oscillatory sweeps over system.phi and shear.gamma0 at one omega, merged
      (studies/rheology/amplitude-3d.toml and linear-3d.toml), and optionally the same
      densities at a lower omega (low-frequency-3d.toml). Per phi, the linear modulus
      G'_lin = the mean over the packings of G' at that phi's smallest gamma0, and the fit
      G'_lin = A (phi - phi_J)^nu (O'Hern, Silbert, Liu & Nagel, PRE 68, 011306 (2003): nu = 1/2
      for linear springs) over the phi above phi_J whose smallest gamma0 is linear (the mean
      I3/I1 there below 1e-3; the others are listed as not linear at that gamma0). The softening
      strain gamma* at which the mean over the packings of G'(gamma0) / G'_lin(the same packing)
      falls to 1/2 (log-log interpolation), and the fit gamma* = C (phi - phi_J)^mu (Otsuki &
      Hayakawa, PRE 90, 042202 (2014): mu = 1). With the second sweep: G' and G'' at the lower
      omega against the first, point by point (paired over the packings), for the quasistatic
      limit and the residual loss modulus (Otsuki & Hayakawa, arXiv:2101.07473).

  rheology_fit.py flow DIR...
      Steady-shear sweeps over system.phi and shear.rate (studies/rheology/flow-curves-3d.toml),
      merged. The paper's scaling, its eqs. (11)-(14): S = |dphi|^y_phi F(rate /
      |dphi|^(y_phi/y_gamma)), collapsed with its y_phi = 1, y_gamma = 2/5 and with both fitted
      (a collapse cost minimised on a grid, y_phi in [0.5, 2], y_gamma in [0.2, 0.8]; see
      collapse_cost for what it counts; an optimum on the grid's edge is flagged). The local
      exponent d ln S / d ln rate at the phi nearest phi_J, rate = 1e-4 ... 1e-1 (the paper:
      y_gamma = 2/5). The yield stress S_c(dphi) above phi_J from Herschel-Bulkley fits over
      rate <= 1e-2 (the paper: S_c ~ dphi^y_phi), its exponent fitted over the phi whose S_c is
      measured rather than extrapolated: S_c > 0, at least 4 rates <= 1e-2, and S at the lowest
      rate within 10% of S_c (the plateau reached). Below phi_J, the Bagnold coefficient
      B = S / rate^2 at the lowest rate and its divergence B ~ (phi_J - phi)^-beta (the paper's
      exponents give beta = 2 y_phi / y_gamma - y_phi = 4; Vagberg, Olsson & Teitel, PRE 93,
      052902 (2016) report beta = 5.0 +- 0.4 for inertial soft disks in 2D), fitted over the phi
      that are in the Bagnold regime at their lowest rates: d ln S / d ln rate over the lowest 3
      rates within 0.25 of 2 (the regime needs rate << |dphi|^(y_phi/y_gamma) = |dphi|^(5/2),
      which the phi close to phi_J do not reach).

phi_J and its standard error are read from a fit of scripts/jamming_fit.py (--jamming FILE, its
jamming-fit.json; or given by --phi-j and --phi-j-stderr), drawn from a normal distribution in
each bootstrap resampling, so that its uncertainty enters every exponent. Which phi are above or
below phi_J, nearest to it, linear, at their yield plateau or in the Bagnold regime is decided
once, on all the data and the given phi_J, and held in every resampling, so that each exponent
is refitted over the same phi. All errors are bootstrap standard errors over the packings
(--bootstrap resamplings). A packing (a seed at one phi) is the same one at every gamma0 or rate
and in every merged sweep (they share the packing store), so a resampling draws the seeds once
per phi, with replacement from those at any point of that phi, and uses that one draw at every
point of the phi (where a drawn seed has no point, it is missing there). Each writes
DIR/rheology-<kind>.json, DIR/rheology-<kind>.md (the tables as docs/rheology.md shows them)
and DIR/rheology-<kind>.png, DIR the first one given.
"""

import argparse
import json
import math
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import sweep_table  # noqa: E402  (the one reader of a collected sweep)
from doc_tables import sigma_text  # noqa: E402

LINEAR_I3_I1 = 1e-3  # the largest mean I3/I1 at which the smallest gamma0 counts as linear
#                      (the default of --linear-i3-i1)

COLLAPSE_Y_PHI, COLLAPSE_Y_GAMMA = (0.5, 2.0), (0.2, 0.8)  # the grid of the fitted collapse
PAPER_Y_PHI, PAPER_Y_GAMMA = 1.0, 0.4
PAIR_OVERLAP = 3  # the fewest points of one curve inside another's range for the pair to count

YIELD_MAX_RATE = 1e-2  # Herschel-Bulkley over the rates up to this
YIELD_MIN_RATES = 4
PLATEAU_TOLERANCE = 0.10  # S at the lowest rate within this fraction of S_c

BAGNOLD_RATES = 3  # the low-rate slope over this many of the lowest rates
BAGNOLD_TOLERANCE = 0.25  # the slope within this of 2

CRITICAL_RATES = (1e-4, 1e-1)

# The rates and amplitudes are read back from text (logarithmic grids): compare with some slack.
SLACK = 1e-9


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


def finite_mean(values):
    """The mean of the finite values, NaN if there is none (without numpy's warning)."""
    finite = [v for v in values if math.isfinite(v)]
    return sum(finite) / len(finite) if finite else math.nan


def power_law(x, y):
    """Exponent and prefactor of y = c x^p by least squares in log-log (finite, positive)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    keep = (x > 0) & (y > 0) & np.isfinite(x) & np.isfinite(y)
    if keep.sum() < 2:
        return math.nan, math.nan
    p, log_c = np.polyfit(np.log(x[keep]), np.log(y[keep]), 1)
    return float(p), float(math.exp(log_c))


def bootstrap(estimate, table, draws, rng, phi_j, phi_j_stderr):
    """Standard errors of the float entries of estimate(table, phi_J) over resampled packings
    and phi_J. table is {(x, phi): {seed: values}}. Per phi, one draw with replacement from the
    seeds found at any x of that phi, used at every x: the packing behind a seed is the same at
    every x, so resampling each x on its own would treat the points of one curve as independent,
    which they are not: where a packing's scatter is shared along its curve, that overstates the
    error of a slope along the curve several times over and understates that of the collapse
    exponents. A drawn seed that has no point at some x is missing there. Resampled entries are
    labelled by their draw position, so that a seed drawn twice gives two entries, paired across
    x."""
    keys_of = {}
    for key in table:
        keys_of.setdefault(key[1], []).append(key)
    pools = {phi: sorted(set().union(*(table[key] for key in keys)))
             for phi, keys in keys_of.items()}
    results = []
    for _ in range(draws):
        resampled = {}
        for phi in sorted(keys_of):
            pool = pools[phi]
            picks = [pool[p] for p in rng.integers(0, len(pool), len(pool))]
            for key in keys_of[phi]:
                by_seed = table[key]
                resampled[key] = {label: by_seed[seed] for label, seed in enumerate(picks)
                                  if seed in by_seed}
        results.append(estimate(resampled, rng.normal(phi_j, phi_j_stderr)))
    names = []
    for r in results:
        names += [n for n, v in r.items() if isinstance(v, float) and n not in names]
    errors = {}
    for name in names:
        values = np.array([r[name] for r in results
                           if isinstance(r.get(name), float) and math.isfinite(r[name])])
        errors[name] = float(values.std(ddof=1)) if len(values) > 1 else math.nan
    return errors


def phi_list(phis):
    return ", ".join(f"{phi:g}" for phi in phis) if phis else "none"


# --- amplitude sweeps --------------------------------------------------------------------------

AMPLITUDE_VALUES = ["G_storage", "G_loss", "I3_I1"]


def curves(table):
    """{phi: {"gamma0": the amplitudes of that phi, ascending; "G_storage", "G_loss", "I3_I1":
    their means over the packings; "ratio": the mean over the packings of G'(gamma0) /
    G'(smallest gamma0) of the same packing; "packings": the number at the smallest gamma0}}.

    The ratio is taken per packing so that gamma* compares each packing with itself: where the
    smallest gamma0 is done for only some of the packings, dividing the mean G' over all of them
    by the mean over that subset would mix packings (whose moduli differ by more than the
    softening near gamma*)."""
    out = {}
    for phi in sorted({k[1] for k in table}):
        gammas = sorted(k[0] for k in table if k[1] == phi)
        shape = {"gamma0": np.array(gammas)}
        for value in AMPLITUDE_VALUES:
            shape[value] = np.array([finite_mean([s[value] for s in table[(g, phi)].values()])
                                     for g in gammas])
        linear = {seed: s["G_storage"] for seed, s in table[(gammas[0], phi)].items()
                  if math.isfinite(s["G_storage"]) and s["G_storage"] > 0}
        shape["ratio"] = np.array([finite_mean([s["G_storage"] / linear[seed]
                                                for seed, s in table[(g, phi)].items()
                                                if seed in linear])
                                   for g in gammas])
        shape["packings"] = len(table[(gammas[0], phi)])
        out[phi] = shape
    return out


def softening_strain(gammas, storage, linear):
    """gamma0 at which G' first falls below linear / 2, interpolated in log-log (linearly in G'
    where it has fallen to zero or below), over the finite values."""
    keep = np.isfinite(storage)
    gammas, storage = np.asarray(gammas)[keep], np.asarray(storage)[keep]
    half = 0.5 * linear
    for k in range(1, len(gammas)):
        if storage[k] < half <= storage[k - 1]:
            x0, x1 = math.log(gammas[k - 1]), math.log(gammas[k])
            if storage[k] > 0:
                y0, y1, y = math.log(storage[k - 1]), math.log(storage[k]), math.log(half)
            else:
                y0, y1, y = storage[k - 1], storage[k], half
            return math.exp(x0 + (y - y0) * (x1 - x0) / (y1 - y0))
    return math.nan


def amplitude_roles(shapes, phi_j, linear_i3_i1=LINEAR_I3_I1):
    """Which phi are above phi_J, and which of those are linear at their smallest gamma0 (mean
    I3/I1 there below linear_i3_i1): decided once, on all the data, for every resampling."""
    above = [phi for phi in sorted(shapes) if phi > phi_j]
    linear = [phi for phi in above if shapes[phi]["I3_I1"][0] < linear_i3_i1]
    return {"phi_J": phi_j, "above": above, "linear": linear,
            "not_linear": {phi: float(shapes[phi]["gamma0"][0])
                           for phi in above if phi not in linear}}


def amplitude_estimate(table, phi_j, roles=None):
    shapes = curves(table)
    if roles is None:
        roles = amplitude_roles(shapes, phi_j)
    result = {}
    for phi, shape in shapes.items():
        result[f"G_lin@{phi}"] = float(shape["G_storage"][0])
        result[f"gamma_star@{phi}"] = float(softening_strain(shape["gamma0"], shape["ratio"],
                                                             1.0))
    fitted = roles["linear"]
    result["nu"], result["A"] = power_law([phi - phi_j for phi in fitted],
                                          [result[f"G_lin@{phi}"] for phi in fitted])
    fitted = roles["above"]
    result["mu"], result["C"] = power_law([phi - phi_j for phi in fitted],
                                          [result[f"gamma_star@{phi}"] for phi in fitted])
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
    shapes = curves(table)
    roles = amplitude_roles(shapes, args.phi_j, args.linear_i3_i1)
    result = amplitude_estimate(table, args.phi_j, roles)
    errors = bootstrap(lambda t, phi_j: amplitude_estimate(t, phi_j, roles), table,
                       args.bootstrap, rng, args.phi_j, args.phi_j_stderr)
    lines = ["| φ | Δφ | smallest γ0 | packings there | G′_lin (mean G′ there) | I3/I1 there | "
             "in the ν fit | γ* (mean G′/G′_lin = 1/2) |", "|---|---|---|---|---|---|---|---|"]
    for phi, shape in shapes.items():
        gamma0 = shape["gamma0"][0]
        if phi in roles["linear"]:
            fitted = "yes"
        elif phi in roles["above"]:
            fitted = f"no: not linear at γ0 = {gamma0:g}"
        else:
            fitted = "no: below φ_J"
        lines.append(
            f"| {phi:g} | {phi - args.phi_j:.4f} | {gamma0:g} | {shape['packings']} | "
            f"{result[f'G_lin@{phi}']:.4g} ± {errors[f'G_lin@{phi}']:.2g} | "
            f"{shape['I3_I1'][0]:.1e} | {fitted} | "
            f"{result[f'gamma_star@{phi}']:.3g} ± {errors[f'gamma_star@{phi}']:.2g} |")
    lines += ["", "| exponent | granrheo | expected | deviation |", "|---|---|---|---|",
              f"| ν, G′_lin ∝ Δφ^ν (φ = {phi_list(roles['linear'])}) | {result['nu']:.3f} ± "
              f"{errors['nu']:.3f} | 1/2 (O'Hern et al. 2003) | "
              f"{sigma_text(result['nu'], 0.5, errors['nu'])} |",
              f"| μ, γ* ∝ Δφ^μ (φ = {phi_list(roles['above'])}) | {result['mu']:.3f} ± "
              f"{errors['mu']:.3f} | 1 (Otsuki & Hayakawa 2014) | "
              f"{sigma_text(result['mu'], 1.0, errors['mu'])} |",
              "", f"ν is fitted over the φ above φ_J whose smallest γ0 is linear (mean I3/I1 there "
              f"below {args.linear_i3_i1:g}); γ* is where the mean over the packings of G′(γ0) / "
              "G′(smallest γ0) of the same packing falls to 1/2."]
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
    result["smallest_gamma0"] = {str(phi): float(shape["gamma0"][0])
                                 for phi, shape in shapes.items()}
    result["nu_phis"], result["mu_phis"] = roles["linear"], roles["above"]
    result["not_linear"] = {str(phi): g for phi, g in roles["not_linear"].items()}
    result["stderr"] = errors
    result["phi_J"], result["phi_J_stderr"] = args.phi_j, args.phi_j_stderr
    finish(root, "amplitude", result, lines, args,
           lambda figure: draw_amplitude(figure, table, shapes, result, roles, args.phi_j))


def read_omega(root):
    description = json.loads((root / "sweep.json").read_text())
    for line in description.get("base_config", "").splitlines():
        if line.strip().startswith("omega ="):
            return float(line.split("=")[1])
    fail(f"{root}/sweep.json: no shear.omega")


def draw_amplitude(figure, table, shapes, result, roles, phi_j):
    left, middle, right = figure.subplots(1, 3)
    for phi, shape in shapes.items():
        gammas = shape["gamma0"]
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
    phis = roles["above"]
    if not phis:
        return
    dphi = np.array(phis) - phi_j
    linear = np.array([phi in roles["linear"] for phi in phis])
    g_lin = np.array([result[f"G_lin@{phi}"] for phi in phis])
    right.loglog(dphi[linear], g_lin[linear], "o", color="C0", label=r"$G'_{lin}$")
    if (~linear).any():
        right.loglog(dphi[~linear], g_lin[~linear], "o", color="C0", mfc="none",
                     label=r"$G'_{lin}$, not linear")
    right.loglog(dphi, [result[f"gamma_star@{phi}"] for phi in phis], "s", color="C1",
                 label=r"$\gamma^*$")
    grid = np.geomspace(dphi.min(), dphi.max(), 20)
    right.loglog(grid, result["A"] * grid ** result["nu"], "-", color="C0",
                 label=rf"$\nu = {result['nu']:.2f}$")
    right.loglog(grid, result["C"] * grid ** result["mu"], "--", color="C1",
                 label=rf"$\mu = {result['mu']:.2f}$")
    right.set_xlabel(r"$\phi - \phi_J$")
    right.legend(fontsize="x-small")


# --- flow curves -------------------------------------------------------------------------------

def flow_means(table):
    """{phi: (rates, mean S)} over the packings, ascending in rate, of the points whose mean is
    finite and positive: one without (its packings all failed, or a mean stress that noise made
    negative at a low rate) has no logarithm, and is dropped rather than its whole curve."""
    out = {}
    for phi in sorted({k[1] for k in table}):
        rates = np.array(sorted(k[0] for k in table if k[1] == phi))
        s = np.array([finite_mean([p["S_mean"] for p in table[(r, phi)].values()])
                      for r in rates])
        keep = np.isfinite(s) & (s > 0)
        out[phi] = (rates[keep], s[keep])
    return out


def collapse_terms(means, phi_j, y_phi, y_gamma, phi_j_nominal=None):
    """(sum of squares, number of points compared), arrays over the exponent pairs (y_phi,
    y_gamma, broadcast), of collapse_cost. The branch of a phi is its side of phi_j_nominal
    (phi_j if None), so that it does not change with the phi_J drawn in a resampling; a curve
    that the drawn phi_J puts on the other side is left out of that resampling's collapse."""
    y_phi, y_gamma = np.broadcast_arrays(np.atleast_1d(np.asarray(y_phi, dtype=float)),
                                         np.atleast_1d(np.asarray(y_gamma, dtype=float)))
    shift = y_phi / y_gamma
    sides = phi_j if phi_j_nominal is None else phi_j_nominal
    branches = {+1: [], -1: []}
    for phi, (rates, s) in means.items():
        side, dphi = np.sign(phi - sides), phi - phi_j
        if side == 0 or np.sign(dphi) != side or abs(dphi) < 1e-9 or len(rates) < 2:
            continue
        branches[int(side)].append((np.log(rates), np.log(s), math.log(abs(dphi))))
    total, count = np.zeros(y_phi.shape), np.zeros(y_phi.shape, dtype=int)
    for curves_of_branch in branches.values():
        for a, (rates_a, s_a, d_a) in enumerate(curves_of_branch):
            for b, (rates_b, s_b, d_b) in enumerate(curves_of_branch):
                if a == b:
                    continue
                # Point i of a at ln rate_a,i - shift ln|dphi_a| lies on curve b's ln rate axis
                # at ln rate_a,i - shift (ln|dphi_a| - ln|dphi_b|): interpolating there in the
                # unscaled curve b covers every exponent pair at once.
                at = rates_a[:, None] - shift[None, :] * (d_a - d_b)
                inside = (at >= rates_b[0]) & (at <= rates_b[-1])
                residual = s_a[:, None] - np.interp(at, rates_b, s_b) - y_phi[None, :] * (d_a - d_b)
                overlap = inside.sum(axis=0)
                counted = overlap >= PAIR_OVERLAP
                total += np.where(counted, np.where(inside, residual ** 2, 0.0).sum(axis=0), 0.0)
                count += np.where(counted, overlap, 0)
    return total, count


def collapse_cost(means, phi_j, y_phi, y_gamma, phi_j_nominal=None):
    """Mean squared spread in ln(S / |dphi|^y_phi) between the curves of different phi on the
    same side of phi_J, at the same scaled rate: each point against the linear interpolation in
    log-log of every other curve of its branch whose range covers its abscissa. A pair of curves
    counts only where at least PAIR_OVERLAP points of one fall inside the other's range, and the
    cost is inf where the points counted number fewer than half of those at the paper's
    exponents (y_phi = 1, y_gamma = 2/5) or none: without that, exponents that slide the curves
    apart until a few points overlap win by having little left to compare. A float for scalar
    exponents, an array for arrays."""
    total, count = collapse_terms(means, phi_j, y_phi, y_gamma, phi_j_nominal)
    paper = collapse_terms(means, phi_j, PAPER_Y_PHI, PAPER_Y_GAMMA, phi_j_nominal)[1][0]
    enough = (count > 0) & (count >= 0.5 * paper)
    cost = np.where(enough, total / np.maximum(count, 1), math.inf)
    return float(cost[0]) if np.ndim(y_phi) == 0 and np.ndim(y_gamma) == 0 else cost


def fit_collapse(means, phi_j, phi_j_nominal=None):
    """(y_phi, y_gamma, cost, on the grid's edge, at the overlap limit) minimising collapse_cost
    on a grid over COLLAPSE_Y_PHI x COLLAPSE_Y_GAMMA, refined around the grid's best (within the
    grid); None where no exponent pair gives a finite cost. On the edge: the optimum may lie
    outside the grid. At the overlap limit: exponent pairs next to it have too little overlap to
    be compared (cost inf), so the optimum may be held there by that rule rather than by the
    data."""
    (phi_low, phi_high), (gamma_low, gamma_high) = COLLAPSE_Y_PHI, COLLAPSE_Y_GAMMA
    y_phi, y_gamma = np.meshgrid(np.linspace(phi_low, phi_high, 61),
                                 np.linspace(gamma_low, gamma_high, 61), indexing="ij")
    y_phi, y_gamma = y_phi.ravel(), y_gamma.ravel()
    cost = collapse_cost(means, phi_j, y_phi, y_gamma, phi_j_nominal)
    if not np.isfinite(cost).any():
        return None
    k = int(np.argmin(cost))
    i, j = divmod(k, 61)
    limit = bool(np.isinf(cost.reshape(61, 61)[max(i - 1, 0):i + 2, max(j - 1, 0):j + 2]).any())

    def on_edge(p, g):
        return bool(min(p - phi_low, phi_high - p, g - gamma_low, gamma_high - g) < 1e-9)

    edge = on_edge(y_phi[k], y_gamma[k])
    best = (float(y_phi[k]), float(y_gamma[k]), float(cost[k]))
    step_phi, step_gamma = (phi_high - phi_low) / 60, (gamma_high - gamma_low) / 60
    fine_phi, fine_gamma = np.meshgrid(
        np.linspace(max(phi_low, best[0] - step_phi), min(phi_high, best[0] + step_phi), 11),
        np.linspace(max(gamma_low, best[1] - step_gamma), min(gamma_high, best[1] + step_gamma),
                    11), indexing="ij")
    fine_phi, fine_gamma = fine_phi.ravel(), fine_gamma.ravel()
    cost = collapse_cost(means, phi_j, fine_phi, fine_gamma, phi_j_nominal)
    limit = limit or bool(np.isinf(cost).any())
    k = int(np.argmin(cost))
    if cost[k] < best[2]:
        best = (float(fine_phi[k]), float(fine_gamma[k]), float(cost[k]))
    return best + (edge or on_edge(best[0], best[1]), limit)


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


def yield_fit(rates, s):
    """(S_c, n, the number of rates <= YIELD_MAX_RATE, S at the lowest rate / S_c) of the
    Herschel-Bulkley fit over those rates (NaN for fewer than three: three parameters)."""
    keep = rates <= YIELD_MAX_RATE * (1 + SLACK)
    rates, s = rates[keep], s[keep]
    if len(rates) < 3:
        return math.nan, math.nan, len(rates), math.nan
    s_c, _, n, _ = herschel_bulkley(rates, s)
    return s_c, n, len(rates), float(s[0] / s_c) if s_c > 0 else math.nan


def yield_exclusion(s_c, count, plateau):
    """Why a phi's S_c does not enter the yield exponent (None if it does): S_c is to be
    measured, not extrapolated: positive, from enough rates, with the lowest rate's S on the
    plateau (within PLATEAU_TOLERANCE of S_c)."""
    if count < YIELD_MIN_RATES:
        return f"{count} rates ≤ {YIELD_MAX_RATE:g} (needs {YIELD_MIN_RATES})"
    if not (math.isfinite(s_c) and s_c > 0):
        return "S_c ≤ 0"
    if not abs(plateau - 1.0) <= PLATEAU_TOLERANCE:
        return f"no plateau: S at the lowest rate = {plateau:.2f} S_c"
    return None


def bagnold_fit(rates, s):
    """(d ln S / d ln rate over the lowest BAGNOLD_RATES rates, S / rate^2 at the lowest)."""
    slope = power_law(rates[:BAGNOLD_RATES], s[:BAGNOLD_RATES])[0] \
        if len(rates) >= BAGNOLD_RATES else math.nan
    return slope, float(s[0] / rates[0] ** 2) if len(rates) else math.nan


def bagnold_exclusion(slope):
    """Why a phi's S / rate^2 does not enter beta (None if it does): its lowest rates are to be
    in the Bagnold regime, S ~ rate^2."""
    if not math.isfinite(slope):
        return f"fewer than {BAGNOLD_RATES} rates"
    if abs(slope - 2.0) > BAGNOLD_TOLERANCE:
        return f"not Bagnold: low-rate slope {slope:.2f}"
    return None


def flow_roles(means, phi_j):
    """Which phi are above and below phi_J and nearest it, which of those above enter the yield
    exponent and which below enter beta (with the others' reasons): decided once, on all the
    data and the given phi_J, and held in every resampling so that each fit keeps its phi."""
    phis = sorted(means)
    roles = {"phi_J": phi_j, "above": [phi for phi in phis if phi > phi_j],
             "below": [phi for phi in phis if phi < phi_j],
             "nearest": min(phis, key=lambda phi: abs(phi - phi_j)),
             "yield": [], "bagnold": [], "excluded": {}}
    for phi in roles["above"]:
        s_c, _, count, plateau = yield_fit(*means[phi])
        reason = yield_exclusion(s_c, count, plateau)
        if reason:
            roles["excluded"][phi] = reason
        else:
            roles["yield"].append(phi)
    for phi in roles["below"]:
        reason = bagnold_exclusion(bagnold_fit(*means[phi])[0])
        if reason:
            roles["excluded"][phi] = reason
        else:
            roles["bagnold"].append(phi)
    return roles


def flow_estimate(table, phi_j, roles=None):
    """The flow exponents at phi_J (the roles of the phi decided at roles["phi_J"], from this
    table if roles is None). Every per-phi entry is there for every phi, NaN where it does not
    apply."""
    means = flow_means(table)
    if roles is None:
        roles = flow_roles(means, phi_j)
    result = {}
    fit = fit_collapse(means, phi_j, roles["phi_J"])
    y_phi, y_gamma, cost, edge, limit = fit if fit else (math.nan,) * 3 + (False, False)
    result["y_phi"], result["y_gamma"], result["collapse_cost"] = y_phi, y_gamma, cost
    result["collapse_on_grid_edge"], result["collapse_at_overlap_limit"] = edge, limit
    result["collapse_cost_paper"] = collapse_cost(means, phi_j, PAPER_Y_PHI, PAPER_Y_GAMMA,
                                                  roles["phi_J"])
    result["collapse_points_paper"] = int(collapse_terms(means, phi_j, PAPER_Y_PHI, PAPER_Y_GAMMA,
                                                         roles["phi_J"])[1][0])
    result["collapse_points"] = int(collapse_terms(means, phi_j, y_phi, y_gamma,
                                                   roles["phi_J"])[1][0]) if fit else 0
    rates, s = means[roles["nearest"]]
    window = ((rates >= CRITICAL_RATES[0] * (1 - SLACK))
              & (rates <= CRITICAL_RATES[1] * (1 + SLACK)))
    result["critical_exponent"], _ = power_law(rates[window], s[window])
    for phi, (rates, s) in means.items():
        s_c = n = plateau = slope = b = math.nan
        if phi in roles["above"]:
            s_c, n, _, plateau = yield_fit(rates, s)
        elif phi in roles["below"]:
            slope, b = bagnold_fit(rates, s)
        result[f"S_c@{phi}"], result[f"n@{phi}"] = float(s_c), float(n)
        result[f"plateau@{phi}"] = float(plateau)
        result[f"bagnold_slope@{phi}"], result[f"B@{phi}"] = float(slope), float(b)
    result["yield_exponent"], _ = power_law([phi - phi_j for phi in roles["yield"]],
                                            [result[f"S_c@{phi}"] for phi in roles["yield"]])
    exponent, _ = power_law([phi_j - phi for phi in roles["bagnold"]],
                            [result[f"B@{phi}"] for phi in roles["bagnold"]])
    result["beta"] = -exponent
    return result


def flow(args, rng):
    root = pathlib.Path(args.dirs[0])
    table = read_points(args.dirs, ["shear.rate", "system.phi"], ["S_mean"])
    if not table:
        fail(f"{root}: no point is done")
    means = flow_means(table)
    if not any(len(rates) for rates, _ in means.values()):
        fail(f"{root}: no point has a finite, positive mean S_mean")
    roles = flow_roles(means, args.phi_j)
    result = flow_estimate(table, args.phi_j, roles)
    if not math.isfinite(result["y_phi"]):
        fail(f"{root}: no collapse: at no exponent pair on the grid do two curves on one side of "
             f"phi_J = {args.phi_j:g} overlap at {PAIR_OVERLAP} or more points (the phi done: "
             f"{phi_list(sorted(means))})")
    errors = bootstrap(lambda t, phi_j: flow_estimate(t, phi_j, roles), table, args.bootstrap,
                       rng, args.phi_j, args.phi_j_stderr)
    edge = (f" (on the grid's edge, y_φ ∈ [{COLLAPSE_Y_PHI[0]:g}, {COLLAPSE_Y_PHI[1]:g}], "
            f"y_γ ∈ [{COLLAPSE_Y_GAMMA[0]:g}, {COLLAPSE_Y_GAMMA[1]:g}]: the optimum may lie "
            "outside)") if result["collapse_on_grid_edge"] else ""
    if result["collapse_at_overlap_limit"]:
        edge += (" (next to exponents with too little overlap to compare: the optimum may be "
                 "held by that limit)")
    lines = ["| exponent | granrheo | the paper / literature | deviation |", "|---|---|---|---|",
             f"| y_φ (collapse){edge} | {result['y_phi']:.3f} ± {errors['y_phi']:.3f} | 1 | "
             f"{sigma_text(result['y_phi'], 1.0, errors['y_phi'])} |",
             f"| y_γ (collapse){edge} | {result['y_gamma']:.3f} ± {errors['y_gamma']:.3f} | 2/5 | "
             f"{sigma_text(result['y_gamma'], 0.4, errors['y_gamma'])} |",
             f"| d ln S / d ln γ̇ at φ = {roles['nearest']:g}, γ̇ = {CRITICAL_RATES[0]:g} … "
             f"{CRITICAL_RATES[1]:g} | {result['critical_exponent']:.3f} ± "
             f"{errors['critical_exponent']:.3f} | 2/5 | "
             f"{sigma_text(result['critical_exponent'], 0.4, errors['critical_exponent'])} |",
             f"| S_c ∝ Δφ^a (Herschel–Bulkley S_c, φ = {phi_list(roles['yield'])}) | "
             f"{result['yield_exponent']:.3f} ± {errors['yield_exponent']:.3f} | y_φ = 1 | "
             f"{sigma_text(result['yield_exponent'], 1.0, errors['yield_exponent'])} |",
             f"| β, S/γ̇² ∝ (φ_J − φ)^−β at the lowest rate, φ = {phi_list(roles['bagnold'])} | "
             f"{result['beta']:.2f} ± {errors['beta']:.2f} | 4 (the paper's exponents); "
             f"5.0 ± 0.4 (Vågberg et al., 2D) | {sigma_text(result['beta'], 4.0, errors['beta'])} "
             "against 4 |",
             "", f"Collapse cost (mean squared spread of ln S/|Δφ|^y_φ, over the pairs of curves "
             f"that overlap at ≥ {PAIR_OVERLAP} points, and only at exponents where the points "
             "compared are at least half those at the paper's): fitted "
             f"{result['collapse_cost']:.3g} ({result['collapse_points']} points), the paper's "
             f"exponents {result['collapse_cost_paper']:.3g} "
             f"({result['collapse_points_paper']} points).", "",
             f"S_c ∝ Δφ^a over the φ above φ_J whose Herschel–Bulkley fit (γ̇ ≤ "
             f"{YIELD_MAX_RATE:g}) has S_c > 0, at least {YIELD_MIN_RATES} rates, and S at the "
             f"lowest rate within {PLATEAU_TOLERANCE:.0%} of S_c (the plateau reached, S_c "
             f"measured rather than extrapolated): φ = {phi_list(roles['yield'])}.",
             "", f"β over the φ below φ_J in the Bagnold regime at their lowest rates: "
             f"d ln S / d ln γ̇ over the lowest {BAGNOLD_RATES} rates within "
             f"{BAGNOLD_TOLERANCE:g} of 2 (it needs γ̇ ≪ |Δφ|^(y_φ/y_γ) = |Δφ|^(5/2)): "
             f"φ = {phi_list(roles['bagnold'])}.", "",
             "| φ | Δφ | S_c (HB, γ̇ ≤ 1e-2) | HB n | S(lowest γ̇) / S_c | low-rate slope | "
             "S/γ̇² at the lowest γ̇ | fit |", "|---|---|---|---|---|---|---|---|"]
    for phi in sorted(means):
        used = ("S_c" if phi in roles["yield"] else "β" if phi in roles["bagnold"]
                else f"no: {roles['excluded'][phi]}" if phi in roles["excluded"] else "")
        if phi in roles["above"]:
            lines.append(f"| {phi:g} | {phi - args.phi_j:+.4f} | {result[f'S_c@{phi}']:.3g} ± "
                         f"{errors[f'S_c@{phi}']:.2g} | {result[f'n@{phi}']:.2f} ± "
                         f"{errors[f'n@{phi}']:.2f} | {result[f'plateau@{phi}']:.2f} | | | "
                         f"{used} |")
        elif phi in roles["below"]:
            lines.append(f"| {phi:g} | {phi - args.phi_j:+.4f} | | | | "
                         f"{result[f'bagnold_slope@{phi}']:.2f} ± "
                         f"{errors[f'bagnold_slope@{phi}']:.2f} | {result[f'B@{phi}']:.3g} ± "
                         f"{errors[f'B@{phi}']:.2g} | {used} |")
    result["nearest_phi"] = roles["nearest"]
    result["yield_phis"], result["beta_phis"] = roles["yield"], roles["bagnold"]
    result["excluded"] = {str(phi): reason for phi, reason in roles["excluded"].items()}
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
    result["jamming_fit"] = args.jamming  # where phi_J came from (None: --phi-j)
    (root / f"rheology-{kind}.json").write_text(
        json.dumps(sweep_table.finite_or_none(result), indent=2, allow_nan=False) + "\n")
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
    parser.add_argument("--jamming", metavar="FILE",
                        help="the jamming-fit.json of scripts/jamming_fit.py: phi_J and its error")
    parser.add_argument("--phi-j", type=float, help="phi_J, instead of --jamming")
    parser.add_argument("--phi-j-stderr", type=float,
                        help="with --phi-j: its standard error (default 0)")
    parser.add_argument("--linear-i3-i1", type=float, default=LINEAR_I3_I1,
                        help="amplitude: the largest mean I3/I1 at a density's smallest gamma0 "
                             f"for its G' to enter the nu fit (default {LINEAR_I3_I1:g})")
    parser.add_argument("--bootstrap", type=int, default=200)
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args(argv)
    if (args.jamming is None) == (args.phi_j is None):
        parser.error("give phi_J by --jamming FILE or by --phi-j, one of the two")
    if args.jamming is not None:
        if args.phi_j_stderr is not None:
            parser.error("--phi-j-stderr goes with --phi-j; --jamming gives its own error")
        try:
            fit = json.loads(pathlib.Path(args.jamming).read_text())
            args.phi_j, args.phi_j_stderr = float(fit["phi_J"]), float(fit["phi_J_stderr"])
            fit_dimension = int(fit["dimension"])
        except (OSError, ValueError, KeyError, TypeError) as error:
            parser.error(f"--jamming {args.jamming}: not a jamming fit ({error!r})")
        for root in args.dirs + ([args.low] if args.low else []):
            if sweep_table.dimension(root) != fit_dimension:
                parser.error(f"--jamming {args.jamming} is a {fit_dimension}D fit; {root} is a "
                             f"{sweep_table.dimension(root)}D sweep")
    elif args.phi_j_stderr is None:
        args.phi_j_stderr = 0.0
    if not (math.isfinite(args.phi_j) and math.isfinite(args.phi_j_stderr)
            and args.phi_j_stderr >= 0):
        parser.error(f"phi_J = {args.phi_j} +- {args.phi_j_stderr}: not a finite value with a "
                     "finite, non-negative error")
    rng = np.random.default_rng(1)
    (amplitude if args.kind == "amplitude" else flow)(args, rng)


if __name__ == "__main__":
    main()
