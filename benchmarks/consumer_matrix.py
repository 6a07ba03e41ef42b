"""Which consumer reads which emitted file class: every consumer (tests/support/consumers.py) on a few
oracles of a scene in each profile/target, against the Aer statevector of qrmc's own circuit.  Prints the
markdown table of docs/providers.md.

    python benchmarks/consumer_matrix.py --scene tiny2d --pixels 0,4
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tests"))

from support.consumers import CONSUMERS, installed, probability_one  # noqa: E402
from test_consumers import emitted, oracle_circuit, reference  # noqa: E402

CLASSES = [("portable", "openqasm"), ("compact", "openqasm"), ("portable", "braket"), ("portable", "qasm2")]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scene", default="tiny2d")
    ap.add_argument("--pixels", default="0,4", help="pixel indices (channel r)")
    args = ap.parse_args()
    pixels = [int(p) for p in args.pixels.split(",")]
    refs = {i: reference(*oracle_circuit(args.scene, i, 0)) for i in pixels}
    print(f"<!-- {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {platform.node()}, "
          f"python benchmarks/consumer_matrix.py --scene {args.scene} --pixels {args.pixels} -->")
    print("| consumer | " + " | ".join(f"{t} ({p})" for p, t in CLASSES) + " |")
    print("| --- |" + " --- |" * len(CLASSES))
    for consumer in CONSUMERS:
        if not installed(consumer):
            print(f"| {consumer} | " + " | ".join("not installed" for _ in CLASSES) + " |")
            continue
        cells = []
        for profile, target in CLASSES:
            worst, why = 0.0, None
            for i in pixels:
                text, _, objective = emitted(args.scene, i, 0, profile, target)
                try:
                    worst = max(worst, abs(probability_one(consumer, text, objective, target) - refs[i]))
                except BaseException as exc:  # noqa: BLE001 - pyo3 panics are BaseException
                    if isinstance(exc, KeyboardInterrupt):
                        raise
                    why = f"{type(exc).__name__}: {str(exc).splitlines()[0][:60]}" if str(exc) else type(exc).__name__
                    break
            cells.append(f"no ({why})" if why else f"yes ({worst:.0e})")
        print(f"| {consumer} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
