"""Exact Pr(out = 1) of one oracle of a compile folder on one backend, timed (reading apart); with
--circuit ESTIMATOR, that estimator's run in circuit mode instead (Q^k A with shots, the runner's code).

    python benchmarks/one_oracle.py FOLDER [--file px_7_4_r.qasm] [--backend aer|ddsim] [--threads 1]
    python benchmarks/one_oracle.py FOLDER --file px_5_6_r.qasm --backend ddsim --circuit iqae --epsilon 0.01

Prints one JSON line: file, qubits, gates, backend, threads, read_s, simulate_s (prepare + probability,
or the whole circuit-mode estimate), p (or the estimate and its records)."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folder")
    ap.add_argument("--file", default=None, help="default: the manifest's first file")
    ap.add_argument("--backend", default="aer", choices=["aer", "ddsim"])
    ap.add_argument("--threads", type=int, default=1, help="Aer's OpenMP threads")
    ap.add_argument("--circuit", default=None, metavar="ESTIMATOR", help="time a circuit-mode estimate instead")
    ap.add_argument("--epsilon", type=float, default=0.01, help="with --circuit: the target half-width")
    args = ap.parse_args(argv)
    from qrmc.run.oracle_files import load_oracle, read_oracles
    from qrmc.run.simulators import make_simulator
    _, entries = read_oracles(args.folder)
    e = next(x for x in entries if args.file in (None, x.file))
    t0 = time.perf_counter()
    qc = load_oracle(e)
    t1 = time.perf_counter()
    out = {"file": e.file, "qubits": qc.num_qubits, "gates": sum(qc.count_ops().values()),
           "backend": args.backend, "threads": args.threads, "read_s": round(t1 - t0, 2)}
    if args.circuit:
        from qrmc.run.runner import RunSettings, estimate_group
        from qrmc.run.simulators import set_worker_threads
        set_worker_threads(args.threads)
        settings = RunSettings(mode="circuit", estimator=args.circuit, epsilon=args.epsilon, backend=args.backend)
        row = estimate_group([e], settings, oracle=qc)[0]
        out.update(simulate_s=round(time.perf_counter() - t1, 2), estimate=row["estimate"], records=row["records"])
    else:
        sim = (make_simulator("aer", device="cpu", threads=args.threads) if args.backend == "aer"
               else make_simulator("ddsim"))
        out.update(p=sim.probability(sim.prepare(qc), e.objective), simulate_s=round(time.perf_counter() - t1, 2))
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
