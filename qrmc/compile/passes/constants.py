"""Transformation: sample qubits that are constant |0> or |1> on every reachable walker.

RY(0) leaves |0>: every path term that needs that qubit at 1 can never fire and goes.  RY(pi) makes
|1>: the qubit is dropped from the controls.  Either way the op goes; the statevector is unchanged
but for the constant qubit itself (docs/circuits.md: the layout records it as constant).
"""

from __future__ import annotations

import math
from dataclasses import replace

from qrmc.compile.circuit.ir import Oracle, PathTerm, Sample
from qrmc.compile.circuit.multiplex import ZERO_ANGLE

__all__ = ["fold_constant_samples"]


def fold_constant_samples(oracle: Oracle) -> Oracle:
    zero, one = set(), set()
    ops = []
    for op in oracle.ops:
        if isinstance(op, Sample) and len(op.controls) == 0:
            a = op.angles[0]
            if abs(a) <= ZERO_ANGLE:
                zero.add(op.target)
                continue
            if abs(a - math.pi) <= ZERO_ANGLE:
                one.add(op.target)
                continue
        ops.append(op)
    out = []
    for op in ops:
        if isinstance(op, PathTerm):
            if any(q in zero and bit == 1 or q in one and bit == 0 for q, bit in op.controls):
                continue
            op = replace(op, controls=tuple((q, b) for q, b in op.controls if q not in zero | one))
        out.append(op)
    constants = dict(oracle.facts.constant_qubits)
    constants.update({q: 0 for q in zero})
    constants.update({q: 1 for q in one})
    return oracle.with_ops(out).with_facts(constant_qubits=tuple(sorted(constants.items())))
