"""RMSE against oracle calls for the amplitude estimators on a one-qubit A (a = 0.3).

    python benchmarks/convergence_1q.py --out docs/img/convergence_1q.png \
        --json docs/data/convergence_1q.json [--seeds 30] [--quick]

For each estimator and each max_oracle_calls on a log grid, runs `--seeds` seeded exact
samplers, and reports RMSE against the mean calls N actually used, the log-log slope,
and C = RMSE·N/sqrt(a(1−a)) (π is a Heisenberg-like bound; Monte Carlo has C = sqrt(N)).
C_CR is the Cramér–Rao value N/sqrt(Σ m(2k+1)²) of the circuits each run chose: the C an
efficient estimator reaches on that schedule, so C/C_CR measures the estimator and C_CR
the schedule.
"""
from __future__ import annotations

import argparse
import datetime
import json
import math
import platform
import sys
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from qrmc.run.estimators import Budget, ExactSampler, make_estimator  # noqa: E402
from qrmc.run.estimators.angles import information  # noqa: E402

NAMES = ["bae", "fae", "iqae", "mlae", "mc"]
QUANTUM = {"bae", "fae", "iqae", "mlae"}


def measure(estimator, make_sampler, a, budget, seeds):
    """RMSE, bias, coverage, C and the schedule's Cramér–Rao C over `seeds` runs at one budget."""
    errors, calls, covered, bound = [], [], 0, []
    for seed in range(seeds):
        est = estimator.estimate(make_sampler(seed), Budget(max_oracle_calls=budget))
        errors.append(est.value - a)
        calls.append(est.oracle_calls)
        covered += est.ci_low <= a <= est.ci_high
        # Cramér–Rao value of C for the circuits this run chose: Fisher 4·m·(2k+1)² in θ (a diluted
        # circuit's times its efficiency).
        bound.append(est.oracle_calls / math.sqrt(information(est.records, a)))
    errors = np.array(errors)
    rmse = float(np.sqrt(np.mean(errors ** 2)))
    mean_calls = float(np.mean(calls))
    return {
        "max_oracle_calls": budget,
        "mean_calls": mean_calls,
        "rmse": rmse,
        "bias": float(np.mean(errors)),
        "coverage": covered / seeds,
        "C": rmse * mean_calls / math.sqrt(a * (1 - a)),
        "C_cramer_rao": float(np.mean(bound)),
    }


def run_point(task):
    name, a, budget, seeds = task
    return name, measure(make_estimator(name), lambda seed: ExactSampler(a, np.random.SeedSequence([seed, budget])),
                         a, budget, seeds)


def fit_slope(points, min_calls=0.0):
    chosen = [p for p in points if p["mean_calls"] >= min_calls and p["rmse"] > 0]
    x = np.log([p["mean_calls"] for p in chosen])
    y = np.log([p["rmse"] for p in chosen])
    return float(np.polyfit(x, y, 1)[0])


def summarise(name, points, a):
    asymptotic = [p for p in points if p["mean_calls"] >= 1000]
    constants = [p["C"] for p in asymptotic]
    return {
        "slope": fit_slope(points),
        "slope_N_ge_1000": fit_slope(points, 1000),
        # C at fixed slope -1 (quantum) or -1/2 (MC, reported as RMSE·sqrt(N/(a(1-a)))).
        "C_geomean_N_ge_1000": float(np.exp(np.mean(np.log(constants)))),
        "C_min": float(min(constants)),
        "C_max": float(max(constants)),
        "C_cramer_rao_N_ge_1000": float(np.mean([p["C_cramer_rao"] for p in asymptotic])),
        "mc_constant": float(np.exp(np.mean([math.log(p["rmse"] * math.sqrt(p["mean_calls"] / (a * (1 - a))))
                                             for p in asymptotic]))) if name == "mc" else None,
        "points": points,
    }


def plot(results, a, path, title=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5))
    markers = {"bae": "*", "fae": "o", "iqae": "s", "mlae": "^", "mc": "D"}
    for name in NAMES:
        pts = results[name]["points"]
        n = [p["mean_calls"] for p in pts]
        ax.loglog(n, [p["rmse"] for p in pts], marker=markers[name], lw=1.2,
                  label=f"{name} (slope {results[name]['slope']:.2f})")
    all_n = [p["mean_calls"] for r in results.values() for p in r["points"]]
    grid = np.geomspace(min(all_n), max(all_n), 50)
    spread = math.sqrt(a * (1 - a))
    ax.loglog(grid, math.pi * spread / grid, "k--", lw=1, label=r"$\pi\sqrt{a(1-a)}/N$ ($N^{-1}$)")
    ax.loglog(grid, spread / np.sqrt(grid), "k:", lw=1, label=r"$\sqrt{a(1-a)/N}$ ($N^{-1/2}$)")
    ax.set_xlabel("oracle calls N")
    ax.set_ylabel("RMSE of a")
    ax.set_title(title or f"Amplitude estimation, one-qubit A, a = {a}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="docs/img/convergence_1q.png")
    parser.add_argument("--json", default="docs/data/convergence_1q.json")
    parser.add_argument("--seeds", type=int, default=30)
    parser.add_argument("--quick", action="store_true", help="fewer budgets and seeds (smoke run)")
    parser.add_argument("--a", type=float, default=0.3)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args(argv)

    if args.quick:
        budgets, seeds = np.geomspace(1e2, 1e4, 5), min(args.seeds, 8)
    else:
        budgets, seeds = np.geomspace(1e2, 1e5, 13), args.seeds
    budgets = [int(round(b)) for b in budgets]
    tasks = [(name, args.a, b, seeds) for name in NAMES for b in budgets]
    # Largest budgets first so the pool's two workers finish together.
    tasks.sort(key=lambda t: -t[2] * (1 if t[0] in QUANTUM else 0.01))

    start = time.time()
    with Pool(args.jobs) as pool:
        finished = pool.map(run_point, tasks, chunksize=1)
    elapsed = time.time() - start

    points = {name: [] for name in NAMES}
    for name, point in finished:
        points[name].append(point)
    results = {}
    for name in NAMES:
        points[name].sort(key=lambda p: p["max_oracle_calls"])
        results[name] = summarise(name, points[name], args.a)
        results[name]["options"] = {key: value for key, value in vars(make_estimator(name)).items()
                                    if isinstance(value, (int, float, str)) and not key.startswith("_")}

    report = {
        "command": " ".join([Path(sys.argv[0]).as_posix()] + (argv if argv is not None else sys.argv[1:])),
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "machine": f"{platform.machine()}, {platform.system()}, python {platform.python_version()}, "
                   f"numpy {np.__version__}",
        "elapsed_s": round(elapsed, 1),
        "a": args.a,
        "seeds": seeds,
        "budgets": budgets,
        "estimators": results,
    }
    for path in (Path(args.out), Path(args.json)):
        path.parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(report, indent=1) + "\n")
    plot(results, args.a, args.out)

    print(f"{'name':6} {'slope':>7} {'slope(N>=1e3)':>14} {'C geomean':>10} {'C range':>16} {'C_CR':>6}")
    for name in NAMES:
        r = results[name]
        print(f"{name:6} {r['slope']:7.3f} {r['slope_N_ge_1000']:14.3f} {r['C_geomean_N_ge_1000']:10.2f} "
              f"{r['C_min']:7.2f}-{r['C_max']:<7.2f} {r['C_cramer_rao_N_ge_1000']:6.2f}")
    print(f"mc: RMSE*sqrt(N/(a(1-a))) = {results['mc']['mc_constant']:.2f} (1 for an ideal sample mean)")
    print(f"{len(tasks)} points x {seeds} seeds in {elapsed:.1f} s; wrote {args.json} and {args.out}")


if __name__ == "__main__":
    main()
