"""Soundness, calibration and efficiency of the estimators, qrmc against qiskit-algorithms.

    python benchmarks/estimators_vs_qiskit.py --json docs/data/estimators_vs_qiskit.json \
        [--seeds 300] [--estimators bae,iqae,mlae,fae] [--qiskit]

An estimator may carry options, `name@key=value,...` (e.g. `iqae@alpha_split=miqae`),
so variants run side by side; their names are split on ';' then (`--estimators
"iqae;iqae@alpha_split=miqae"`) when any has a comma.

For every estimator, amplitude a and budget (max_oracle_calls N, or epsilon) it runs
`--seeds` seeded exact samplers (`ExactSampler`) and reports
- coverage: fraction of runs whose interval holds a (nominal 0.95);
- C = RMSE·N/sqrt(a(1−a)) with N the mean true oracle calls Σ shots·(2k+1);
- worst: the largest |error|·N/sqrt(a(1−a)) over the seeds (alias tails);
- calibration: mean half-width / RMSE (1.96 for a calibrated 95% interval).
- ±C: the standard error of C (delta method on the mean squared error);
- >20: runs whose |error|·N/sqrt(a(1−a)) exceeds 20 (each run's own N).
With `--qiskit` (needs the `bench` extra: qiskit-algorithms) the same one-qubit A,
Ry(2θ)|0>, goes through qiskit-algorithms' IQAE, MLAE and FAE with a seeded
StatevectorSampler; their N is the true call count (qiskit reports Σ shots·k for IQAE
and MLAE), and qrmc's estimators are run at the same mean N in the same table.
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

AMPLITUDES = [0.0, 1e-4, 0.01, 0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 1 - 1e-4, 1.0]
BUDGETS = [100, 1000, 10_000, 100_000]
EPSILONS = [0.1, 0.01, 0.001]


def summarise(a: float, errors, calls, covered, half_widths) -> dict:
    """Coverage, RMSE, C, worst error and calibration of one (estimator, a, budget) point."""
    errors = np.asarray(errors, dtype=float)
    rmse = float(np.sqrt(np.mean(errors ** 2)))
    mean_calls = float(np.mean(calls))
    spread = math.sqrt(a * (1 - a))
    out = {
        "runs": int(errors.size),
        "mean_calls": mean_calls,
        "rmse": rmse,
        "bias": float(np.mean(errors)),
        "coverage": float(np.mean(covered)),
        "worst_abs_error": float(np.max(np.abs(errors))),
        "mean_half_width": float(np.mean(half_widths)),
        "calibration": float(np.mean(half_widths) / rmse) if rmse > 0 else None,
        "C": None,
        "worst_sigma_per_N": None,
    }
    if spread > 0:
        out["C"] = rmse * mean_calls / spread
        out["worst_sigma_per_N"] = out["worst_abs_error"] * mean_calls / spread
        # The issue's tail goal is a bound on the worst run; how many runs pass it says more than
        # the one worst run.
        out["runs_over_20"] = int(np.sum(np.abs(errors) * np.asarray(calls, dtype=float) / spread > 20))
        if errors.size > 1 and rmse > 0:
            # Standard error of C by the delta method on the mean squared error: a few large
            # errors make it large, so two designs' C on the same seeds can be compared with it.
            se_mse = float(np.std(errors ** 2, ddof=1)) / math.sqrt(errors.size)
            out["C_se"] = se_mse / (2 * rmse) * mean_calls / spread
    return out


def from_spec(spec: str):
    """`name` or `name@key=value,...` (values JSON where they parse): a registered
    estimator with options, e.g. `iqae@alpha_split=miqae` or `bae@shots=8`."""
    name, _, rest = spec.partition("@")
    options = {}
    for item in filter(None, rest.split(",")):
        key, _, text = item.partition("=")
        try:
            options[key] = json.loads(text)
        except json.JSONDecodeError:
            options[key] = text
    return make_estimator(name, **options)


def qrmc_runs(task) -> dict:
    """Raw runs of one (estimator, a, budget) point over the seeds [lo, hi)."""
    name, a, kind, value, lo, hi = task
    estimator = from_spec(name)
    budget = Budget(max_oracle_calls=int(value)) if kind == "calls" else Budget(epsilon=value)
    out = {"errors": [], "calls": [], "covered": [], "widths": [], "info": [], "rounds": [], "notes": 0, "mode_noted": []}
    for seed in range(lo, hi):
        est = estimator.estimate(ExactSampler(a, np.random.SeedSequence([seed, 20261216])), budget)
        out["errors"].append(est.value - a)
        out["calls"].append(est.oracle_calls)
        out["covered"].append(est.ci_low <= a <= est.ci_high)
        out["widths"].append(est.half_width)
        out["info"].append(information(est.records, a))
        out["rounds"].append(len(est.records))  # circuits submitted: one job each on a device
        out["notes"] += bool(getattr(est, "notes", ()))
        out["mode_noted"].append(any("separate modes" in note for note in est.notes))
    return out


def qrmc_point(task) -> dict:
    name, a, kind, value, seeds = task
    return merge_point(task, [qrmc_runs((name, a, kind, value, 0, seeds))])


def merge_point(task, parts) -> dict:
    """One point's summary from its seed chunks (in seed order)."""
    name, a, kind, value, _ = task
    raw = {key: [x for part in parts for x in part[key]] for key in ("errors", "calls", "covered", "widths")}
    point = summarise(a, raw["errors"], raw["calls"], raw["covered"], raw["widths"])
    point.update({"estimator": name, "a": a, kind: value, "runs_with_notes": sum(p["notes"] for p in parts)})
    noted = np.array([x for part in parts for x in part.get("mode_noted", [])], dtype=bool)
    if noted.size == len(raw["errors"]) and a * (1 - a) > 0:
        # The note on separate posterior modes: how many runs carry it, and how many of the long
        # runs (beyond 20 and 100 sigma/N) it flags.
        scaled = np.abs(raw["errors"]) * np.asarray(raw["calls"], dtype=float) / math.sqrt(a * (1 - a))
        point.update({"runs_with_mode_note": int(noted.sum()),
                      "runs_over_20_with_mode_note": int(noted[scaled > 20].sum()),
                      "runs_over_100": int(np.sum(scaled > 100)),
                      "runs_over_100_with_mode_note": int(noted[scaled > 100].sum())})
    rounds = [x for part in parts for x in part.get("rounds", [])]
    if rounds:
        point["mean_rounds"] = float(np.mean(rounds))
    info = np.array([x for part in parts for x in part.get("info", [])], dtype=float)
    if info.size and info.min() > 0:
        # The C an efficient estimator reaches on the circuits the runs chose:
        # RMSE_a = sqrt(a(1-a) / Σ m n²) per run (Fisher information π²n² per shot in t; a diluted
        # circuit's times its efficiency, angles.information).
        point["cramer_rao_C"] = float(point["mean_calls"] * np.sqrt(np.mean(1 / info)))
    if kind == "epsilon":
        point["hit_epsilon"] = float(np.mean(np.array(raw["widths"]) <= value * (1 + 1e-9)))
    return point


def run_points(pool, tasks, chunk: int = 50, progress=None) -> list[dict]:
    """Points of `tasks`, their seeds split into chunks so the workers stay balanced.

    Chunks run round-robin over the points (every point's first chunk, then every
    second one, ...), and `progress(points)` is called with the points merged from the
    chunks done so far, so a sweep stopped early leaves every point with about as many
    seeds (each point's `runs` says how many).
    """
    pieces = [(i, (n, a, kind, v, lo, min(lo + chunk, seeds)))
              for i, (n, a, kind, v, seeds) in enumerate(tasks) for lo in range(0, seeds, chunk)]
    pieces.sort(key=lambda p: (p[1][4], p[0]))
    grouped: dict[int, dict] = {}
    for j, raw in pool.imap_unordered(_indexed_runs, list(enumerate(pieces))):
        i, (_, _, _, _, lo, _) = pieces[j]
        grouped.setdefault(i, {})[lo] = raw
        if progress is not None:
            progress(_merged(tasks, grouped))
    return _merged(tasks, grouped)


def _indexed_runs(item):
    j, (_, piece) = item
    return j, qrmc_runs(piece)


def _merged(tasks, grouped) -> list[dict]:
    return [merge_point(tasks[i], [parts[lo] for lo in sorted(parts)]) for i, parts in sorted(grouped.items())]


# --------------------------------------------------------------------------- qiskit
def _qiskit_problem(a: float):
    from qiskit import QuantumCircuit
    from qiskit_algorithms import EstimationProblem

    prep = QuantumCircuit(1)
    prep.ry(2 * math.atan2(math.sqrt(a), math.sqrt(1 - a)), 0)
    return EstimationProblem(state_preparation=prep, objective_qubits=[0])


def qiskit_point(task) -> dict:
    """qiskit-algorithms 0.4 on the one-qubit A; N is the true Σ shots·(2k+1)."""
    method, a, setting, seeds = task
    from qiskit.primitives import StatevectorSampler
    from qiskit_algorithms import (FasterAmplitudeEstimation, IterativeAmplitudeEstimation,
                                   MaximumLikelihoodAmplitudeEstimation)

    problem = _qiskit_problem(a)
    errors, calls, covered, widths = [], [], [], []
    for seed in range(seeds):
        if method == "qiskit-iqae":
            sampler = StatevectorSampler(default_shots=100, seed=seed)
            algo = IterativeAmplitudeEstimation(epsilon_target=setting, alpha=0.05, sampler=sampler)
            res = algo.estimate(problem)
            n = 100 * sum(2 * k + 1 for k in res.powers)
            low, high = res.confidence_interval
        elif method == "qiskit-mlae":
            sampler = StatevectorSampler(default_shots=100, seed=seed)
            algo = MaximumLikelihoodAmplitudeEstimation(evaluation_schedule=int(setting), sampler=sampler,
                                                        minimizer=_grid_minimizer)
            res = algo.estimate(problem)
            n = 100 * sum(2 * k + 1 for k in res.evaluation_schedule)
            low, high = algo.compute_confidence_interval(res, alpha=0.05, kind="likelihood_ratio")
        else:
            sampler = StatevectorSampler(seed=seed)
            algo = FasterAmplitudeEstimation(delta=0.05, maxiter=int(setting), sampler=sampler)
            res = algo.estimate(problem)
            n = res.num_oracle_queries
            low, high = res.confidence_interval
        errors.append(res.estimation - a)
        calls.append(n)
        covered.append(low <= a <= high)
        widths.append((high - low) / 2)
    point = summarise(a, errors, calls, covered, widths)
    point.update({"estimator": method, "a": a, "setting": setting})
    return point


def _grid_minimizer(fun, bounds):
    """qiskit MLAE's default brute-force grid is slow at 7 levels: 5,000 points (> 70 per
    likelihood period at k = 64) and a bounded Brent step around the best one."""
    from scipy.optimize import minimize_scalar

    (lo, hi), = bounds
    grid = np.linspace(lo, hi, 5000)
    values = [fun(x) for x in grid]
    i = int(np.argmin(values))
    left, right = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    res = minimize_scalar(fun, bounds=(left, right), method="bounded")
    return float(res.x) if res.fun <= values[i] else float(grid[i])


QISKIT_SETTINGS = {  # 10³–10⁵ true calls; MLAE past 5 levels takes minutes per run
    "qiskit-iqae": [0.01, 1e-3],
    "qiskit-mlae": [4, 5],
    "qiskit-fae": [2, 3],
}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", default="docs/data/estimators_vs_qiskit.json")
    parser.add_argument("--seeds", type=int, default=300)
    parser.add_argument("--estimators", default="bae,iqae,mlae,fae")
    parser.add_argument("--amplitudes", default=",".join(map(repr, AMPLITUDES)))
    parser.add_argument("--budgets", default=",".join(map(str, BUDGETS)))
    parser.add_argument("--epsilons", default=",".join(map(str, EPSILONS)))
    parser.add_argument("--qiskit", action="store_true", help="also run qiskit-algorithms (bench extra)")
    parser.add_argument("--qiskit-seeds", type=int, default=50)
    parser.add_argument("--qiskit-a", default="0.3,0.5")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--table", metavar="JSON", help="only print the table of a written (or partial) sweep")
    args = parser.parse_args(argv)
    if args.table:
        print_table(json.loads(Path(args.table).read_text()))
        return

    sep = ";" if ";" in args.estimators or "@" in args.estimators else ","
    names = [s for s in args.estimators.split(sep) if s]
    amplitudes = [float(x) for x in args.amplitudes.split(",") if x]
    budgets = [int(float(x)) for x in args.budgets.split(",") if x]
    epsilons = [float(x) for x in args.epsilons.split(",") if x]
    tasks = [(n, a, "calls", b, args.seeds) for n in names for a in amplitudes for b in budgets]
    tasks += [(n, a, "epsilon", e, args.seeds) for n in names for a in amplitudes for e in epsilons]
    tasks.sort(key=lambda t: -(t[3] if t[2] == "calls" else 0.3 / t[3]))
    qtasks = []
    if args.qiskit:
        qtasks = [(m, float(a), s, args.qiskit_seeds) for m, settings in QISKIT_SETTINGS.items()
                  for a in args.qiskit_a.split(",") for s in settings]

    start = time.time()

    def write(points, qpoints, complete):
        report = {
            "command": " ".join([Path(sys.argv[0]).as_posix()] + (argv if argv is not None else sys.argv[1:])),
            "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "machine": f"{platform.machine()}, {platform.system()}, python {platform.python_version()}, "
                       f"numpy {np.__version__}",
            "elapsed_s": round(time.time() - start, 1),
            "seeds": args.seeds,
            "complete": complete,  # False: a sweep stopped early; each point's runs say how far it got
            "points": sorted(points, key=lambda p: (p["estimator"], "epsilon" in p, p["a"], p.get("calls", 0))),
            "qiskit": qpoints,
        }
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(args.json).with_suffix(".json.tmp")
        tmp.write_text(json.dumps(report, indent=1) + "\n")
        tmp.replace(args.json)
        return report

    with Pool(args.jobs) as pool:
        points = run_points(pool, tasks, progress=lambda pts: write(pts, [], False))
        qpoints = pool.map(qiskit_point, qtasks, chunksize=1) if qtasks else []
    if qpoints:  # qrmc at the same mean N as each qiskit point
        same = [(n, q["a"], "calls", int(round(q["mean_calls"])), args.qiskit_seeds)
                for q in qpoints for n in names]
        with Pool(args.jobs) as pool:
            matched = run_points(pool, same)
        for q, i in zip(qpoints, range(0, len(matched), len(names))):
            q["qrmc_same_N"] = matched[i:i + len(names)]
    report = write(points, qpoints, True)
    elapsed = report["elapsed_s"]

    print_table(report)
    print(f"{len(tasks) + len(qtasks)} points in {elapsed:.0f} s; wrote {args.json}")


def print_table(report: dict) -> None:
    def fmt(x, spec):
        return "—" if x is None else format(x, spec)

    qpoints = report.get("qiskit", [])
    print(f"{'estimator':12} {'a':>8} {'budget':>9} {'runs':>5} {'N':>9} {'cover':>6} {'C':>6} {'worst':>7} {'hw/RMSE':>7} {'CR':>5} {'±C':>5} {'>20':>4} {'modes':>5} {'>20m':>4}")
    for p in report["points"] + [r for q in qpoints for r in [q] + q.get("qrmc_same_N", [])]:
        budget = p.get("calls", p.get("epsilon", p.get("setting")))
        print(f"{p['estimator']:12} {p['a']:8.4g} {budget:9.4g} {p['runs']:5d} {p['mean_calls']:9.0f} "
              f"{p['coverage']:6.3f} {fmt(p['C'], '6.2f')} {fmt(p['worst_sigma_per_N'], '7.1f')} "
              f"{fmt(p['calibration'], '7.2f')} {fmt(p.get('cramer_rao_C'), '5.2f')} {fmt(p.get('C_se'), '5.2f')} {fmt(p.get('runs_over_20'), '4d')} "
              f"{fmt(p.get('runs_with_mode_note'), '5d')} {fmt(p.get('runs_over_20_with_mode_note'), '4d')}")


if __name__ == "__main__":
    main()
