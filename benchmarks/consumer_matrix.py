"""Which consumer reads which emitted file class: every consumer (tests/support/consumers.py) on a few
oracles of a scene in each profile/target, against the Aer statevector of qrmc's own circuit.  Prints the
markdown table of docs/providers.md.

    python benchmarks/consumer_matrix.py --scene tiny2d
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tests"))

from support.consumers import CONSUMERS, installed, probability_one  # noqa: E402
from test_consumers import emitted, oracle_circuit, reference, sample  # noqa: E402

CLASSES = [("portable", "openqasm"), ("compact", "openqasm"), ("portable", "braket"), ("portable", "qasm2")]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scene", default="tiny2d")
    args = ap.parse_args()
    pixels = sample(args.scene, False)  # the default suite's sample: one non-trivial oracle and the middle one
    refs = {p: reference(*oracle_circuit(args.scene, *p)) for p in pixels}
    print(f"<!-- {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {platform.node()}, "
          f"python benchmarks/consumer_matrix.py --scene {args.scene}: pixels {pixels}, "
          f"Pr(1) = {[round(r, 6) for r in refs.values()]} -->")
    print("| consumer | " + " | ".join(f"{t} ({p})" for p, t in CLASSES) + " |")
    print("| --- |" + " --- |" * len(CLASSES))
    for consumer in CONSUMERS:
        if not installed(consumer):
            print(f"| {consumer} | " + " | ".join("not installed" for _ in CLASSES) + " |")
            continue
        cells = []
        for profile, target in CLASSES:
            worst, why = 0.0, None
            for p in pixels:
                text, _, objective = emitted(args.scene, *p, profile, target)
                try:
                    worst = max(worst, abs(probability_one(consumer, text, objective, target) - refs[p]))
                except BaseException as exc:  # noqa: BLE001 - pyo3 panics are BaseException
                    if isinstance(exc, KeyboardInterrupt):
                        raise
                    why = f"{type(exc).__name__}: {str(exc).splitlines()[0][:60]}" if str(exc) else type(exc).__name__
                    break
            cells.append(f"no ({why})".replace("|", "/") if why else f"yes (max error {worst:.0e})")
        print(f"| {consumer} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
