"""RMSE against oracle calls in circuit mode: Q^k A of a real room2d oracle run with shots in Aer.

    python benchmarks/convergence_circuit.py --file px_1_3_r.qasm \
        --out docs/img/convergence_room2d_circuit.png --json docs/data/convergence_room2d_circuit.json

Compiles room2d (compact profile) unless --folder names a compile output, reads one oracle back from
its QASM file, and for each estimator and call budget runs `--seeds` seeded estimates whose every
circuit Q^k A is simulated by Aer with shots (qrmc's circuit mode, kept-state reuse on: one cache of
|psi_k> shared by every seed and estimator, so each k is simulated once).  The reference value is
Aer's exact Pr(out = 1) of A.  Also reports max_k |Pr_k(circuit) − sin²((2k+1)θ)| over every k run:
the circuit obeying the Grover law is what makes circuit and exact mode agree.
"""
from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from convergence_1q import NAMES, measure, plot, summarise  # noqa: E402
from qrmc.compile.compiler import compile_scene  # noqa: E402
from qrmc.run.estimators import make_estimator  # noqa: E402
from qrmc.run.oracle_files import load_oracle, read_oracles  # noqa: E402
from qrmc.run.samplers import CircuitSampler, GroverCircuits  # noqa: E402
from qrmc.run.simulators import AerSimulatorBackend  # noqa: E402


def run_point(circuits, name, a, budget, seeds):
    def sampler(seed):
        return CircuitSampler(circuits, np.random.SeedSequence([seed, budget, NAMES.index(name)]))
    return measure(make_estimator(name), sampler, a, budget, seeds)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--folder", default=None, help="a `qrmc compile` output (default: compile room2d)")
    parser.add_argument("--file", default="px_1_3_r.qasm")
    parser.add_argument("--out", default="docs/img/convergence_room2d_circuit.png")
    parser.add_argument("--json", default="docs/data/convergence_room2d_circuit.json")
    parser.add_argument("--seeds", type=int, default=30)
    parser.add_argument("--max-budget", type=float, default=1e4)
    parser.add_argument("--points", type=int, default=9)
    args = parser.parse_args(argv)

    with tempfile.TemporaryDirectory() as tmp:
        folder = args.folder
        if folder is None:
            folder = os.path.join(tmp, "room2d")
            compile_scene("scenes/room2d.yaml", folder, profile="compact")
        _, entries = read_oracles(folder)
        entry = next((e for e in entries if e.file == args.file), None)
        if entry is None:
            sys.exit(f"{args.file} is not in {folder}/manifest.json")
        sim = AerSimulatorBackend()
        oracle = sim.prepare(load_oracle(entry))
    a = sim.probability(oracle, entry.objective)
    circuits = GroverCircuits(sim, oracle, entry.objective)
    budgets = [int(round(b)) for b in np.geomspace(1e2, args.max_budget, args.points)]

    start = time.time()
    results = {}
    for name in NAMES:
        points = [run_point(circuits, name, a, b, args.seeds) for b in budgets]
        results[name] = summarise(name, points, a)
        print(f"{name}: slope {results[name]['slope']:.3f}, C {results[name]['C_geomean_N_ge_1000']:.2f}, "
              f"{time.time() - start:.0f} s", flush=True)
    elapsed = time.time() - start

    theta = math.asin(math.sqrt(a))
    law = {k: abs(float(np.sum(np.abs(state.reshape(-1, 2, 2**entry.objective)[:, 1, :]) ** 2))
                  - math.sin((2 * k + 1) * theta) ** 2)
           for k, state in circuits.kept_states().items()}
    report = {
        "command": " ".join([Path(sys.argv[0]).as_posix()] + (argv if argv is not None else sys.argv[1:])),
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, python {platform.python_version()}",
        "elapsed_s": round(elapsed, 1), "file": entry.file, "num_qubits": entry.num_qubits,
        "a": a, "seeds": args.seeds, "budgets": budgets,
        "grover_iterations_simulated": circuits.iterations, "kept_states_checked": len(law),
        "max_k_checked": max(law), "max_law_deviation": max(law.values()),
        "estimators": results,
    }
    for path in (Path(args.out), Path(args.json)):
        path.parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(report, indent=1) + "\n")
    plot(results, a, args.out, title=f"Circuit mode, room2d {entry.file} ({entry.num_qubits} qubits), a = {a:.4f}")
    print(f"Grover law: max deviation {report['max_law_deviation']:.2e} over {len(law)} k up to {max(law)}; "
          f"{circuits.iterations} Grover iterations simulated; {elapsed:.0f} s; wrote {args.json}, {args.out}")


if __name__ == "__main__":
    main()
