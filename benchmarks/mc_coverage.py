"""Exact coverage of the Monte Carlo estimator (`mc`), no sampling: Clopper–Pearson at a fixed
number of shots, and epsilon mode by dynamic programming over the looks.

A sweep of 1,000 seeds tells a shortfall of 0.01 from noise only at about two standard errors;
this computes the coverage itself.  The distribution of ones at each pilot look is that of the
runs still going, convolved with the next batch's binomial.  Epsilon mode's design before the
seventh pass (stop at the first look of 100, 200, 400, ... shots whose interval of all shots is
at most 2·epsilon wide) is computed beside today's (a pilot, then a fresh final stage).

    python benchmarks/mc_coverage.py --json docs/data/mc_exact_coverage.json
    python benchmarks/mc_coverage.py --plot docs/img/mc_coverage.png      # 250 amplitudes, 1.5 minutes
"""
from __future__ import annotations

import argparse
import datetime
import json
import math
import platform
import sys

import numpy as np
from scipy.signal import fftconvolve
from scipy.special import betaincinv
from scipy.stats import binom

from qrmc.run.estimators.intervals import clopper_pearson
from qrmc.run.estimators.montecarlo import RESERVE, shots_for_half_width

AMPLITUDES = [1e-4, 0.01, 0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 1 - 1e-4]
BUDGETS = [100, 1000, 10_000, 100_000]
EPSILONS = [0.1, 0.01, 0.001]


def clopper_pearson_all(shots: int, alpha: float, k=None) -> tuple[np.ndarray, np.ndarray]:
    """Clopper–Pearson bounds for the counts k (default every count 0..shots), vectorised."""
    k = np.arange(shots + 1, dtype=float) if k is None else np.asarray(k, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        low = np.where(k > 0, betaincinv(np.maximum(k, 1), shots - k + 1, alpha / 2), 0.0)
        high = np.where(k < shots, betaincinv(k + 1, np.maximum(shots - k, 1), 1 - alpha / 2), 1.0)
    return low, high


def fixed_coverage(a: float, shots: int, alpha: float) -> float:
    low, high = clopper_pearson_all(shots, alpha)
    pmf = binom.pmf(np.arange(shots + 1), shots, a)
    return float(pmf[(low <= a) & (a <= high)].sum())


def final_stage(a: float, shots: int, alpha: float, epsilon: float) -> tuple[float, float]:
    """Pr(covered and at most 2·epsilon wide), Pr(wider) of a fresh stage of `shots` shots."""
    sd = math.sqrt(shots * a * (1 - a))
    k = np.arange(max(0, math.floor(shots * a - 14 * sd - 14)), min(shots, math.ceil(shots * a + 14 * sd + 14)) + 1)
    pmf = binom.pmf(k, shots, a)
    low, high = clopper_pearson_all(shots, alpha, k)
    narrow = (high - low) / 2 <= epsilon
    return float(pmf[narrow & (low <= a) & (a <= high)].sum()), float(pmf[~narrow].sum())


def staged_coverage(a: float, epsilon: float, alpha: float, batch: int = 100, max_rounds: int = 64) -> dict:
    """Coverage of MonteCarlo's epsilon mode since the seventh pass: pilot looks (doubling,
    pooled) while the next is expected to save the final stage more than it costs, then a
    fresh final stage sized for the pilot interval's end nearest 1/2.  Its shots are decided
    before they are drawn, so a stage's coverage is that of a fixed-size interval.  The rare
    stages after a final stage still too wide are not followed: from there on the runs cover
    at least 1 − alpha·RESERVE (their levels' sum), which gives `lower`; `upper` counts them
    all as covered."""
    level = alpha * (1 - RESERVE)

    def needed(p):
        return shots_for_half_width(clopper_pearson, p, epsilon, level)

    worst = needed(0.5)
    shots = max(1, min(batch, math.ceil(worst / 4)))
    going = binom.pmf(np.arange(shots + 1), shots, a)
    lower = wider = calls = dropped = 0.0
    finals: dict[int, tuple[float, float]] = {}
    for _ in range(max_rounds):
        low, high = clopper_pearson_all(shots, alpha / 10)  # the pilot bound, at a tenth of the rate
        k = np.arange(shots + 1)
        near = np.minimum(np.maximum(0.5, low), high)
        guess = k / shots + (near - k / shots) / math.sqrt(2)
        stop = np.zeros(shots + 1, dtype=bool)
        sizes = np.zeros(shots + 1, dtype=np.int64)
        # Counts below 1e-14 (the FFT's noise floor lies near 1e-17) are dropped, their mass kept
        # out of `lower` and added to `upper`.
        faint = going < 1e-14
        dropped += float(going[faint].sum())
        going = np.where(faint, 0.0, going)
        for i in np.flatnonzero(going):
            sizes[i] = needed(float(near[i]))
            stop[i] = shots + needed(float(guess[i])) >= sizes[i]
        for i in np.flatnonzero(stop & (going > 0)):
            n = int(sizes[i])
            if n not in finals:
                finals[n] = final_stage(a, n, level, epsilon)
            lower += going[i] * finals[n][0]
            wider += going[i] * finals[n][1]
            calls += going[i] * (shots + n)
        going = np.where(stop, 0.0, going)
        if going.sum() < 1e-15:
            break
        going = np.clip(fftconvolve(going, binom.pmf(np.arange(shots + 1), shots, a)), 0.0, None)
        shots *= 2
    return {"lower": lower + wider * (1 - alpha * RESERVE), "upper": lower + wider + dropped, "wider_final": wider,
            "dropped": dropped, "mean_calls": calls,
            "unstopped": float(going.sum())}


def sequential_coverage(a: float, epsilon: float, alpha: float, batch: int = 100, max_rounds: int = 64) -> dict:
    """Coverage, mean shots and the probability of stopping at each look of the design before the
    seventh pass: doubling batches, stopped on the interval of all shots so far."""
    going = binom.pmf(np.arange(batch + 1), batch, a)  # Pr(k ones after the first look, not stopped)
    shots, covered, calls, stops = batch, 0.0, 0.0, []
    for _ in range(max_rounds):
        low, high = clopper_pearson_all(shots, alpha)
        stop = (high - low) / 2 <= epsilon
        hit = going[stop]
        covered += float(hit[(low[stop] <= a) & (a <= high[stop])].sum())
        calls += float(hit.sum()) * shots
        stops.append([shots, float(hit.sum())])
        going = np.where(stop, 0.0, going)
        if going.sum() < 1e-15:
            break
        # The next batch doubles the shots: convolve with Binomial(shots, a).
        going = np.clip(fftconvolve(going, binom.pmf(np.arange(shots + 1), shots, a)), 0.0, None)
        shots *= 2
    return {"coverage": covered, "mean_calls": calls, "unstopped": float(going.sum()), "stops": stops}


def plot(path: str, alpha: float, points: int = 250) -> dict:
    """Exact coverage of both epsilon-mode designs over a in (0, 1/2] (the other half mirrors it);
    returns each epsilon's lowest coverage, before and now."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    grid = np.linspace(0.002, 0.5, points)
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
    lowest = {}
    for ax, eps in zip(axes, (0.1, 0.01)):
        old = [sequential_coverage(a, eps, alpha)["coverage"] for a in grid]
        new = [staged_coverage(a, eps, alpha)["lower"] for a in grid]
        lowest[eps] = (min(old), min(new))
        ax.plot(grid, old, lw=0.8, color="tab:red", label="doubling, stopped on all shots (before)")
        ax.plot(grid, new, lw=0.8, color="tab:blue", label="pilot + fresh final stage (now)")
        ax.axhline(1 - alpha, color="k", lw=0.6, ls="--")
        ax.set_title(f"mc, epsilon {eps}: exact coverage")
        ax.set_xlabel("a")
    axes[0].set_ylabel("coverage")
    axes[0].set_ylim(0.92, 1.0)
    axes[0].legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return lowest


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", default="docs/data/mc_exact_coverage.json")
    parser.add_argument("--confidence", type=float, default=0.95)
    parser.add_argument("--plot", default=None,
                        help="instead of the table, draw both designs' coverage over a fine grid of a to this PNG")
    args = parser.parse_args(argv)
    alpha = 1 - args.confidence
    if args.plot:
        for eps, (old, new) in plot(args.plot, alpha).items():
            print(f"epsilon {eps}: lowest coverage on the grid {old:.4f} before, {new:.4f} now")
        return
    rows = []
    for a in AMPLITUDES:
        for n in BUDGETS:
            rows.append({"a": a, "calls": n, "coverage": fixed_coverage(a, n, alpha)})
        for eps in EPSILONS:
            old = sequential_coverage(a, eps, alpha)
            new = staged_coverage(a, eps, alpha)
            rows.append({"a": a, "epsilon": eps, "coverage": new["lower"], "staged": new,
                         "doubling": {"coverage": old["coverage"], "mean_calls": old["mean_calls"]}})
    for r in rows:
        if "calls" in r:
            print(f"a = {r['a']:<7g} {r['calls']:>7} calls    coverage {r['coverage']:.4f}")
        else:
            new, old = r["staged"], r["doubling"]
            print(f"a = {r['a']:<7g} epsilon {r['epsilon']:<6g} coverage {new['lower']:.4f}-{new['upper']:.4f}, "
                  f"{new['mean_calls']:.0f} calls (doubling on all shots: {old['coverage']:.4f}, {old['mean_calls']:.0f})")
    low = min(rows, key=lambda r: r["coverage"])
    print(f"lowest: {low['coverage']:.4f} at a = {low['a']}, {low.get('calls', low.get('epsilon'))}")
    report = {"command": " ".join(["benchmarks/mc_coverage.py"] + (argv if argv is not None else sys.argv[1:])),
              "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
              "machine": f"{platform.machine()}, {platform.system()}, python {platform.python_version()}, "
                         f"numpy {np.__version__}",
              "confidence": args.confidence, "rows": rows}
    with open(args.json, "w") as handle:
        json.dump(report, handle, indent=1)


if __name__ == "__main__":
    main()
