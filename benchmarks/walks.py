"""Qubits and {cx, u} CX of the coined, history and szegedy walks on the same scenes, in one run.

    python benchmarks/walks.py [--json docs/data/walks.json] [--every N] [--walk W ...] [scenes/*.yaml ...]

Compiles every scene with each walk (portable profile: Qiskit transpiler, {cx, u}, optimization level 1)
and reports the widest oracle, the largest oracle's CX and the CX over all compiled oracles.  A walk a
scene cannot use (coined: a material without a unitary coin; szegedy: an absorbing material) is listed
with the reason.  --every N compiles only every N-th light-map cell (a copy of the scene with
`pixels: {cells: ...}`), the same cells for every walk.
"""

from __future__ import annotations

import argparse
import datetime
import itertools
import json
import os
import platform
import sys
import tempfile
import time

import yaml

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from qrmc.compile.compiler import compile_scene  # noqa: E402
from qrmc.compile.scene.loader import load_scene  # noqa: E402
from qrmc.errors import InputError  # noqa: E402

WALKS = ("coined", "history", "szegedy")


def _subset(path: str, every: int, tmp: str) -> str:
    if every <= 1:
        return path
    scene = load_scene(path)
    cells = sorted(itertools.product(*(range(s) for s in scene.size)), key=lambda c: c[::-1])[::every]
    with open(path) as fh:
        doc = yaml.safe_load(fh)
    doc["pixels"] = {"cells": [list(c) for c in cells]}
    out = os.path.join(tmp, os.path.basename(path))
    with open(out, "w") as fh:
        yaml.safe_dump(doc, fh, sort_keys=False)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenes", nargs="*", default=["scenes/room2d.yaml", "scenes/mirror2d.yaml",
                                                  "scenes/glossy2d.yaml"])
    ap.add_argument("--every", type=int, default=1)
    ap.add_argument("--walk", action="append", choices=WALKS, default=None, help="only these walks")
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    out = {"date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="minutes"),
           "machine": f"{platform.machine()}, {os.cpu_count()} cores", "every": args.every, "scenes": {}}
    with tempfile.TemporaryDirectory() as tmp:
        for path in args.scenes:
            name = os.path.splitext(os.path.basename(path))[0]
            src = _subset(path, args.every, tmp)
            row = {}
            for walk in args.walk or WALKS:
                t0 = time.perf_counter()
                try:
                    res = compile_scene(src, os.path.join(tmp, f"{name}-{walk}"), profile="portable", walk=walk)
                except InputError as exc:
                    row[walk] = {"refused": exc.message}
                    print(f"{name} {walk}: refused: {exc.message}", flush=True)
                    continue
                s = res.stats["summary"]
                row[walk] = {"oracles": s["files"], "max_qubits": s["max_qubits"],
                             "largest_cx": s["largest"]["cx_u"]["cx"], "largest_file": s["largest"]["file"],
                             "total_cx": s["total_cx"], "seconds": time.perf_counter() - t0}
                print(f"{name} {walk}: {row[walk]}", flush=True)
            out["scenes"][name] = row
    print(json.dumps(out, indent=2))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=2)


if __name__ == "__main__":
    main()
