"""Exact Pr(out = 1) of the oracles of every camera hit (or pixel) whose traced walk has absorbed walkers
(walk/trace_walk.py), against the exponential reference: Aer statevector of each optimised oracle.

    sed 's/^steps: 4/steps: 2\nshift: trace/' scenes/cornell3d.yaml > cornell3d_trace2.yaml
    python benchmarks/trace_absorbed_hits.py cornell3d_trace2.yaml docs/data/cornell3d_trace2_absorbed_hits.json
"""
import json
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), '..', 'tests'))
from qrmc.compile.scene.loader import load_scene
from qrmc.compile.walk.walk_model import build_walk
from qrmc.compile.walk.trace_walk import trace_walk
from qrmc.compile.circuit.assemble import assemble
from qrmc.compile.circuit.lower import lower
from qrmc.compile.passes import optimize
from qrmc.compile.validate import check_walks
from qrmc.reference.exponential import exponential_expectations
from support.sim import statevector
from support.walk_numpy import probability_one
m = build_walk(load_scene(sys.argv[1]))
sup = check_walks(m)
exp = exponential_expectations(m) / m.steps
out = []
for k, px in enumerate(m.pixels):
    n = sum(len(st.absorbed) for st in trace_walk(m, px))
    if not n:
        continue
    for ch in range(3):
        t = time.time()
        o = optimize(assemble(m, px, ch, coin_points=sup.coin_points[k]))
        p = probability_one(statevector(lower(o)), o.objective) if o.ops else 0.0
        out.append({"hit": list(px.cell), "direction": px.direction, "absorbed": n, "channel": ch,
                    "qubits": o.layout.num_qubits, "pr": p, "exponential": float(exp[k, ch]), "diff": p - float(exp[k, ch])})
        print(out[-1], round(time.time() - t, 1), flush=True)
json.dump(out, open(sys.argv[2], "w"), indent=1)
