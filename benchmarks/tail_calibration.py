"""Are an estimator's long runs ones its own posterior expected?

    python benchmarks/tail_calibration.py --json /tmp/tail.json --estimators "chebae;chebae@check_target=mode" \
        --points 0.5:1000,0.1:1000,0.01:10000 --seeds 1000 [--jobs 2]

For each (estimator, a, budget N) it runs the seeded exact samplers of
benchmarks/estimators_vs_qiskit.py (`SeedSequence([seed, 20261216])`, so the runs are that
sweep's) and counts the runs whose error exceeds K σ/N (σ = sqrt(a(1 − a)), each run's own N)
for K = 10 and 20, next to the count the posterior of each run's own records predicts: the
sum over runs of the posterior mass (`GridPosterior.from_records`) farther than K σ/N from the
reported value.  For a posterior calibrated in its tails the two agree within Poisson noise; the
predicted count is also a far steadier measure of a tail than the handful of runs beyond 20 σ/N.
Only posterior estimators (chebae, bae) report it.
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

from estimators_vs_qiskit import from_spec  # noqa: E402

from qrmc.run.estimators import Budget, ExactSampler  # noqa: E402
from qrmc.run.estimators.posterior import GridPosterior  # noqa: E402

LEVELS = (10, 20)


def runs(task) -> list:
    """(error·N/σ, posterior mass beyond K σ/N for each K) of seeds [lo, hi)."""
    spec, a, calls, lo, hi = task
    sigma = math.sqrt(a * (1 - a))
    out = []
    for seed in range(lo, hi):
        est = from_spec(spec).estimate(ExactSampler(a, np.random.SeedSequence([seed, 20261216])),
                                       Budget(max_oracle_calls=calls))
        post = GridPosterior.from_records(est.records)
        far = [float(post.w[np.abs(post.a - est.value) > k * sigma / est.oracle_calls].sum()) for k in LEVELS]
        out.append([(est.value - a) * est.oracle_calls / sigma, *far])
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", required=True)
    parser.add_argument("--estimators", default="chebae", help="specs split on ';'")
    parser.add_argument("--points", default="0.5:1000", help="a:N,... (0 < a < 1)")
    parser.add_argument("--seeds", type=int, default=1000)
    parser.add_argument("--jobs", type=int, default=1)
    args = parser.parse_args(argv)
    points = [(float(a), int(n)) for a, n in (item.split(":") for item in args.points.split(","))]
    if any(not 0 < a < 1 for a, _ in points):
        parser.error("--points: every a must lie in (0, 1)")
    if any(n < 1 for _, n in points) or args.seeds < 1 or args.jobs < 1:
        parser.error("--points' budgets, --seeds and --jobs must be at least 1")
    specs = [s for s in args.estimators.split(";") if s]
    chunk = max(1, math.ceil(args.seeds / (4 * args.jobs)))
    tasks = [(spec, a, n, lo, min(lo + chunk, args.seeds))
             for spec in specs for a, n in points for lo in range(0, args.seeds, chunk)]
    start = time.time()
    if args.jobs == 1:
        parts = [runs(task) for task in tasks]
    else:
        with Pool(args.jobs) as pool:
            parts = pool.map(runs, tasks)
    rows = []
    for spec in specs:
        for a, n in points:
            data = np.array([r for task, part in zip(tasks, parts) if task[:3] == (spec, a, n) for r in part])
            row = {"estimator": spec, "a": a, "calls": n, "runs": int(len(data)),
                   "rms": float(np.sqrt(np.mean(data[:, 0] ** 2))), "worst": float(np.max(np.abs(data[:, 0])))}
            for i, k in enumerate(LEVELS):
                row[f"over_{k}"] = int(np.sum(np.abs(data[:, 0]) > k))
                row[f"predicted_over_{k}"] = float(data[:, 1 + i].sum())
            rows.append(row)
            print(f"{spec:28s} a={a:<7g} N={n:<6d} runs={row['runs']} rms={row['rms']:.2f} worst={row['worst']:.1f} "
                  + " ".join(f">{k}: {row[f'over_{k}']} (posterior {row[f'predicted_over_{k}']:.2f})" for k in LEVELS))
    doc = {"command": " ".join(sys.argv), "date": datetime.datetime.now(datetime.timezone.utc).isoformat(),
           "machine": f"{platform.machine()} {platform.python_version()} numpy {np.__version__}",
           "elapsed_s": time.time() - start, "seeds": args.seeds, "points": rows}
    Path(args.json).write_text(json.dumps(doc, indent=1) + "\n")


if __name__ == "__main__":
    main()
