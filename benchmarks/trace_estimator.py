"""One seeded run of a posterior estimator, round by round, seen from the truth.

    python benchmarks/trace_estimator.py --estimator chebae --a 0.5 --calls 10000 --seed 469 [--json out.json]

The run is the sweep's (benchmarks/estimators_vs_qiskit.py: `ExactSampler(a, SeedSequence([seed,
20261216]))`).  Before each round it prints the circuit then run (n = 2k + 1, shots, ones, the
dilution if any) and, from the posterior of the records so far (`GridPosterior.from_records`):
the 1 − alias_risk hull in t = 2θ/π (chebae's: 99.5% by default; 99% for estimators without
one), how far the truth lies outside it in
hull widths, the truth's log density below the posterior's peak, the mass more than half a hull
width outside the hull (what triggers a check round) and the mass beyond a quarter width below
and above it (what triggers a near round).  Last, the run's error in σ/N.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from estimators_vs_qiskit import from_spec  # noqa: E402

from qrmc.run.estimators import Budget, ExactSampler  # noqa: E402
from qrmc.run.estimators.angles import angle_from_amplitude  # noqa: E402
from qrmc.run.estimators.posterior import GridPosterior  # noqa: E402

HULL = 0.99  # the hull of an estimator without an alias_risk


def trace(spec: str, a: float, calls: int, seed: int) -> dict:
    estimator = from_spec(spec)
    level = 1 - estimator.alias_risk if getattr(estimator, "alias_risk", None) else HULL
    est = estimator.estimate(ExactSampler(a, np.random.SeedSequence([seed, 20261216])),
                             Budget(max_oracle_calls=calls))
    truth = float(angle_from_amplitude(a))
    rounds, spent = [], 0
    post = GridPosterior()  # the posterior of the records before round i (from_records adds them the same way)
    for i, record in enumerate(est.records):
        lo, hi = post.hpd_t(level)
        width = hi - lo
        outside = max(lo - truth, truth - hi, 0.0) / width
        k, shots, ones, *dilution = record
        spent += (2 * k + 1) * shots
        rounds.append({
            "round": i, "calls": spent, "n": 2 * k + 1, "shots": shots, "ones": ones,
            "dilution": dilution or None, "hull": [lo, hi], "truth_outside": outside,
            "truth_log_density": float(np.interp(truth, post.t, post.log) - post.log.max()),
            "far_mass": float(post.w[post.far_points(lo, hi, 0.5)].sum()),
            "below_quarter": float(post.cdf_t(lo - 0.25 * width)),
            "above_quarter": float(1.0 - post.cdf_t(hi + 0.25 * width)),
        })
        post.add(*record)
    sigma = math.sqrt(a * (1 - a))
    return {"estimator": spec, "a": a, "calls": calls, "seed": seed, "hull_level": level, "value": est.value,
            "interval": [est.ci_low, est.ci_high], "covered": est.ci_low <= a <= est.ci_high,
            "error_sigma_per_n": abs(est.value - a) * est.oracle_calls / sigma, "notes": list(est.notes),
            "rounds": rounds}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--estimator", default="chebae", help="a spec: name or name@key=value,...")
    parser.add_argument("--a", type=float, required=True, help="the amplitude, in (0, 1)")
    parser.add_argument("--calls", type=int, required=True)
    parser.add_argument("--seed", type=int, required=True)
    parser.add_argument("--json", help="also write every round here")
    args = parser.parse_args(argv)
    if not 0 < args.a < 1:
        parser.error("--a must lie in (0, 1)")
    if args.calls < 1 or args.seed < 0:
        parser.error("--calls must be at least 1 and --seed at least 0")
    try:
        from_spec(args.estimator)
    except (ValueError, KeyError, TypeError) as exc:
        parser.error(f"--estimator {args.estimator!r}: {exc}")
    out = trace(args.estimator, args.a, args.calls, args.seed)
    for r in out["rounds"]:
        dil = "" if r["dilution"] is None else f" s={r['dilution'][0]:.4f},{r['dilution'][1]}"
        print(f"{r['round']:4d} calls={r['calls']:7d} n={r['n']:6d} shots={r['shots']} ones={r['ones']}{dil:16s}"
              f" hull=[{r['hull'][0]:.5f}, {r['hull'][1]:.5f}] out={r['truth_outside']:5.2f}"
              f" log={r['truth_log_density']:7.2f} far={r['far_mass']:.1e}"
              f" below={r['below_quarter']:.1e} above={r['above_quarter']:.1e}")
    print(f"{out['estimator']} a={out['a']} calls={out['calls']} seed={out['seed']}: {out['error_sigma_per_n']:.1f} σ/N, "
          f"interval {'covers' if out['covered'] else 'excludes'} the truth")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
