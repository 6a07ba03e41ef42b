"""Transformation: drop what cannot reach the objective qubit.

A sample no path term reads is dead; walker steps after the last live sample are dead; then a backward
slice from the objective drops every op whose qubits no later kept op (nor the objective) reads, such as
the preparation of a walker nobody looks at.  With no path term left the oracle is the empty circuit
(Pr(out = 1) = 0 exactly).  This keeps Pr(out = 1) and the objective's reduced state, not the garbage
registers' state.
"""

from __future__ import annotations

from qrmc.compile.circuit.history import ControlledPrepare
from qrmc.compile.circuit.ir import Coin, Oracle, PathTerm, Sample, Shift, TraceShift

__all__ = ["drop_dead_code"]


def drop_dead_code(oracle: Oracle) -> Oracle:
    terms = [op for op in oracle.ops if isinstance(op, PathTerm)]
    if not terms:
        return oracle.with_ops([]).with_facts(trivially_zero=True)
    read = {q for t in terms for q, _ in t.controls}
    live = [op for op in oracle.ops if not (isinstance(op, Sample) and op.target not in read)]
    last = max((op.step for op in live if isinstance(op, Sample)), default=0)
    live = [op for op in live if not (isinstance(op, (Coin, Shift, TraceShift, ControlledPrepare))
                                       and op.step > last)]
    needed, kept = {oracle.objective}, []
    for op in reversed(live):
        qubits = set(op.operands())
        if qubits & needed:  # an op on qubits disjoint from all later reads commutes out of sight
            kept.append(op)
            needed |= qubits
    return oracle.with_ops(reversed(kept))
