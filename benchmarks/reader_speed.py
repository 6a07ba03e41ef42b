"""QASM reading side by side: a base tree's reader on its own compile of a scene against this tree's
reader on this tree's compile (the same oracles), alternating file by file so both see the same load.

    python benchmarks/reader_speed.py --base /tmp/base-port --base-folder B --folder F --largest 12
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CHILD = r"""
import json, sys, time
mod = __import__(sys.argv[1], fromlist=["load_qasm_circuit"])
mod.load_qasm_circuit(sys.argv[2])  # warm: imports and first-call costs
for line in sys.stdin:
    t = time.perf_counter(); qc = mod.load_qasm_circuit(line.strip())
    print(json.dumps([time.perf_counter() - t, len(qc.data)]), flush=True)
"""


def reader(tree, module, warm):
    return subprocess.Popen([sys.executable, "-c", CHILD, module, warm], env=dict(os.environ, PYTHONPATH=tree),
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, cwd=tree)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--base", required=True)
    ap.add_argument("--base-folder", required=True)
    ap.add_argument("--folder", required=True)
    ap.add_argument("--largest", type=int, default=12)
    args = ap.parse_args()
    names = sorted((f for f in os.listdir(args.folder) if f.endswith(".qasm")),
                   key=lambda f: -os.path.getsize(os.path.join(args.folder, f)))[:args.largest]
    smallest = names[-1]
    procs = {"base": reader(os.path.abspath(args.base), "qrmc.qasmread", os.path.join(args.base_folder, smallest)),
             "this": reader(HERE, "qrmc.qasm.reader", os.path.join(args.folder, smallest))}
    folders = {"base": args.base_folder, "this": args.folder}
    total = {"base": 0.0, "this": 0.0}
    for name in names:
        for label, proc in procs.items():
            proc.stdin.write(os.path.join(folders[label], name) + "\n")
            proc.stdin.flush()
            seconds, _ = json.loads(proc.stdout.readline())
            total[label] += seconds
    for proc in procs.values():
        proc.stdin.close()
        proc.wait()
    print(json.dumps({"date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                      "machine": f"{platform.machine()}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}",
                      "files": len(names), "base_s": total["base"], "this_s": total["this"],
                      "speedup": total["base"] / total["this"]}, indent=1))


if __name__ == "__main__":
    main()
