"""Run time against error for a whole light map (default room2d, 3 channels), per mode and budget.

    python benchmarks/runtime_room2d.py [--scene scenes/room2d.yaml] [--circuit] [--json FILE]

Compiles once (compact profile), then runs `qrmc run` (2 workers) per configuration, each into a new
results folder, and reports wall time, oracle calls and the RMSE of the estimated pixel values against
the exact quantum values (Aer statevector, same run) and against the exponential classical reference.
With --circuit also circuit mode on the whole map, and on the largest oracle circuit mode with kept
states against every Q^k A simulated from |0...0> (same seeds: the records must be identical).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from qrmc.compile.compiler import compile_scene  # noqa: E402
from qrmc.reference import exponential_lightmap  # noqa: E402
from qrmc.run import RunSettings, run_folder  # noqa: E402
from qrmc.compile.scene.loader import load_scene  # noqa: E402
from qrmc.compile.walk.walk_model import build_walk  # noqa: E402

EXACT_CONFIGS = [
    ("exact", "iqae", 0.02, None), ("exact", "iqae", 0.005, None), ("exact", "iqae", 0.001, None),
    ("exact", "mlae", None, 2000), ("exact", "fae", 0.005, None), ("exact", "mc", None, 2000),
]
CIRCUIT_CONFIGS = [("circuit", "iqae", 0.01, None)]


def rmse(a, b):
    m = np.isfinite(a) & np.isfinite(b)
    return float(np.sqrt(np.mean((a[m] - b[m]) ** 2)))


def scratch_comparison(folder, pixels: int = 2, epsilon: float = 0.01) -> dict:
    """IQAE on the largest oracle, `pixels` seeds, circuit mode with and without kept states."""
    from qrmc.run.estimators import Budget, make_estimator
    from qrmc.run.oracle_files import load_oracle, read_oracles
    from qrmc.run.samplers import CircuitSampler, GroverCircuits
    from qrmc.run.simulators import AerSimulatorBackend

    _, entries = read_oracles(folder)
    entry = max(entries, key=lambda e: (e.num_qubits, e.file))
    sim = AerSimulatorBackend()
    oracle = sim.prepare(load_oracle(entry))
    out = {"file": entry.file, "num_qubits": entry.num_qubits, "pixels": pixels, "epsilon": epsilon}
    records = {}
    for reuse in (True, False):
        circuits = GroverCircuits(sim, oracle, entry.objective, reuse_states=reuse)
        t0 = time.perf_counter()
        records[reuse] = [make_estimator("iqae").estimate(
            CircuitSampler(circuits, np.random.SeedSequence(0, spawn_key=(i,))), Budget(epsilon=epsilon)).records
            for i in range(pixels)]
        name = "kept_states" if reuse else "from_scratch"
        out[name] = {"seconds": round(time.perf_counter() - t0, 1), "grover_iterations": circuits.iterations}
        print(name, json.dumps(out[name]), flush=True)
    out["identical_records"] = records[True] == records[False]
    out["speedup"] = round(out["from_scratch"]["seconds"] / out["kept_states"]["seconds"], 1)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default="scenes/room2d.yaml")
    ap.add_argument("--circuit", action="store_true", help="also run circuit mode (slow)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    reference = exponential_lightmap(build_walk(load_scene(args.scene)))
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        qasm = os.path.join(tmp, "q")
        t0 = time.perf_counter()
        compile_scene(args.scene, qasm, profile="compact")
        compile_s = time.perf_counter() - t0
        configs = EXACT_CONFIGS + (CIRCUIT_CONFIGS if args.circuit else [])
        for mode, est, eps, calls in configs:
            s = RunSettings(mode=mode, estimator=est, epsilon=eps, max_oracle_calls=calls)
            res = run_folder(qasm, s, os.path.join(tmp, f"r-{mode}-{est}-{eps}-{calls}"), workers=args.workers)
            value = np.load(os.path.join(res.out_dir, "lightmap.npy"))
            exact = np.load(os.path.join(res.out_dir, "lightmap_exact.npy"))
            rows.append({"mode": mode, "estimator": est, "epsilon": eps, "max_oracle_calls": calls,
                         "seconds": round(res.seconds, 1),
                         "oracle_calls": int(sum(r["oracle_calls"] for r in res.records)),
                         "rmse_vs_exact_quantum": rmse(value, exact), "rmse_vs_reference": rmse(value, reference)})
            print(json.dumps(rows[-1]), flush=True)
        scratch = scratch_comparison(qasm) if args.circuit else None
    doc = {"date": time.strftime("%Y-%m-%d"), "machine": f"{platform.machine()}, {os.cpu_count()} cores",
           "scene": args.scene, "compile_seconds": round(compile_s, 1), "workers": args.workers, "rows": rows,
           "circuit_kept_states_vs_from_scratch": scratch}
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(doc, fh, indent=2)


if __name__ == "__main__":
    main()
