"""Run estimators on the ideal sampler, for timing two trees against each other (whole process).

    python benchmarks/estimator_time.py --tree /path/to/other/checkout   # that tree's qrmc instead
"""
from __future__ import annotations

import argparse
import sys
import time


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tree", default=None, help="import qrmc from this checkout")
    parser.add_argument("--estimators", default="chebae,bae,iqae,mlae,fae")
    parser.add_argument("--seeds", type=int, default=12)
    parser.add_argument("--calls", type=int, default=10_000)
    parser.add_argument("--a", type=float, default=0.3)
    args = parser.parse_args(argv)
    if args.tree:
        sys.path.insert(0, args.tree)
    import numpy as np
    from qrmc.run.estimators import Budget, ExactSampler, make_estimator

    start = time.perf_counter()
    for name in args.estimators.split(","):
        for seed in range(args.seeds):
            make_estimator(name).estimate(ExactSampler(args.a, np.random.SeedSequence([seed, 5])),
                                          Budget(max_oracle_calls=args.calls))
    print(f"{time.perf_counter() - start:.3f} s")


if __name__ == "__main__":
    main()
