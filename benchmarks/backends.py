"""Exact Pr(out = 1) per simulator backend on the largest oracle of each compile folder, each run in its
own process under a time limit: how large an oracle each backend handles in a minute, and the data
behind the `auto` rule (qrmc.run.simulators.choice.AUTO_DDSIM_QUBITS).

    python benchmarks/backends.py qasm_out/tiny2d qasm_out/room2d ... [--limit 60] [--json out.json]

Aer runs with every core of the machine (one oracle at a time); ddsim is single-threaded.  Times are
prepare + simulate, without reading the QASM (reported apart)."""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time

BACKENDS = ("aer", "ddsim")


def one(folder: str, file: str, backend: str) -> dict:
    from qrmc.run.oracle_files import load_oracle, read_oracles
    from qrmc.run.simulators import make_simulator, threads_per_worker
    _, entries = read_oracles(folder)
    e = next(x for x in entries if x.file == file)
    t0 = time.perf_counter()
    qc = load_oracle(e)
    t1 = time.perf_counter()
    sim = make_simulator(backend, device="cpu", threads=threads_per_worker(1))
    p = sim.probability(sim.prepare(qc), e.objective)
    return {"read_s": t1 - t0, "simulate_s": time.perf_counter() - t1, "p": p}


def largest(folder: str):
    with open(os.path.join(folder, "manifest.json"), encoding="utf-8") as fh:
        files = json.load(fh)["files"]
    live = [f for f in files if not f.get("trivially_zero")] or files
    return max(live, key=lambda f: (f["num_qubits"], f.get("cx", 0)))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="*")
    ap.add_argument("--limit", type=float, default=60.0, help="seconds per backend and oracle")
    ap.add_argument("--json", default=None)
    ap.add_argument("--one", nargs=3, metavar=("FOLDER", "FILE", "BACKEND"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.one:
        print(json.dumps(one(*args.one)))
        return 0
    rows = []
    for folder in args.folders:
        f = largest(folder)
        row = {"folder": os.path.basename(os.path.normpath(folder)), "file": f["file"], "qubits": f["num_qubits"]}
        for b in BACKENDS:
            t = time.perf_counter()
            try:
                out = subprocess.run([sys.executable, __file__, "--one", folder, f["file"], b], capture_output=True,
                                     text=True, timeout=args.limit + 120)  # + reading, which is not timed
                res = json.loads(out.stdout.strip().splitlines()[-1]) if out.returncode == 0 else {"error": out.stderr[-300:]}
            except subprocess.TimeoutExpired:
                res = {"timeout": time.perf_counter() - t}
            if res.get("simulate_s", 0) > args.limit:
                res["over_limit"] = True
            row[b] = res
        if "p" in row["aer"] and "p" in row["ddsim"]:
            row["abs_diff"] = abs(row["aer"]["p"] - row["ddsim"]["p"])
        rows.append(row)
        print(json.dumps(row), flush=True)
    doc = {"date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "machine": f"{platform.machine()}, "
           f"{os.cpu_count()} cores, {platform.platform()}", "limit_s": args.limit,
           "command": "python benchmarks/backends.py " + " ".join(args.folders), "rows": rows}
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(doc, fh, indent=1)
    print("| oracle | qubits | Aer s | ddsim s | |Δp| |")
    print("| --- | --- | --- | --- | --- |")
    for r in rows:
        cell = {b: (f"{r[b]['simulate_s']:.2f}" if "simulate_s" in r[b] else
                    f"> {args.limit:.0f}" if "timeout" in r[b] else "error") for b in BACKENDS}
        diff = f"{r['abs_diff']:.1e}" if "abs_diff" in r else "—"
        print(f"| {r['folder']}/{r['file']} | {r['qubits']} | {cell['aer']} | {cell['ddsim']} | {diff} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
