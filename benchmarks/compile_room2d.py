"""Compile-time and oracle-size benchmark for a scene (default room2d).

    python benchmarks/compile_room2d.py [--scene scenes/room2d.yaml] [--json docs/data/compile_room2d.json]

Reports the wall time of `qrmc compile` (portable profile), the largest oracle's width, depth and CX
after {cx, u} decomposition (Qiskit transpiler, optimization level 1), and the same figures with the
reachability passes switched off, all measured in this one run.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from qrmc.compile.circuit.lower import lower  # noqa: E402
from qrmc.compile.circuit.assemble import assemble  # noqa: E402
from qrmc.compile.compiler import compile_scene  # noqa: E402
from qrmc.qasm.profiles import decompose_cx_u  # noqa: E402
from qrmc.compile.scene.loader import load_scene  # noqa: E402
from qrmc.compile.walk.walk_model import build_walk  # noqa: E402

AUTHORS_CX = 744_685  # the authors' 17-qubit room2d oracle, {cx, u}, Qiskit optimization level 1


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default="scenes/room2d.yaml")
    ap.add_argument("--json", default=None, help="also write the figures here")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        res = compile_scene(args.scene, os.path.join(tmp, "out"), profile="portable")
        wall = time.perf_counter() - t0
    summary = res.stats["summary"]
    big = summary["largest"]
    model = build_walk(load_scene(args.scene))
    t0 = time.perf_counter()
    unopt = max((decompose_cx_u(lower(assemble(model, p, c))) for p in model.pixels for c in range(3)),
                key=lambda qc: qc.count_ops().get("cx", 0))
    unopt_seconds = time.perf_counter() - t0
    figures = {
        "date": time.strftime("%Y-%m-%d"),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
        "scene": args.scene,
        "oracles": summary["files"],
        "compile_seconds": round(wall, 2),
        "largest_file": big["file"],
        "largest_qubits": big["qubits"],
        "largest_cx": big["cx_u"]["cx"],
        "largest_depth": big["cx_u"]["depth"],
        "scene_total_cx": summary["total_cx"],
        "without_reachability_passes": {"largest_cx": unopt.count_ops().get("cx", 0),
                                        "largest_depth": unopt.depth(), "qubits": unopt.num_qubits,
                                        "seconds": round(unopt_seconds, 2)},
        "authors_cx": AUTHORS_CX,
        "fewer_cx_than_authors": round(AUTHORS_CX / max(1, big["cx_u"]["cx"]), 1),
    }
    print(json.dumps(figures, indent=2))
    if args.json:
        os.makedirs(os.path.dirname(args.json) or ".", exist_ok=True)
        with open(args.json, "w") as fh:
            json.dump(figures, fh, indent=2)


if __name__ == "__main__":
    main()
