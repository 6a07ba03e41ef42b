"""Transformation: remove qubits no op touches (but the objective) and renumber the rest."""

from __future__ import annotations

from qrmc.compile.circuit.ir import Layout, Oracle, Register

__all__ = ["compact_qubits", "touched_qubits"]


def touched_qubits(oracle: Oracle) -> set[int]:
    acc = {oracle.objective}
    for op in oracle.ops:
        acc.update(op.operands())
    return acc


def compact_qubits(oracle: Oracle) -> Oracle:
    order = sorted(touched_qubits(oracle))
    m = {q: i for i, q in enumerate(order)}
    regs, removed = [], []
    constants = dict(oracle.facts.constant_qubits)
    for r in oracle.layout.registers:
        kept = tuple(m[q] for q in r.qubits if q in m)
        if kept:
            regs.append(Register(r.name, kept))
        for q in r.qubits:
            if q not in m:
                removed.append((r.name, constants.get(q, "unused")))
    return oracle.with_ops([op.remap(m) for op in oracle.ops], layout=Layout(tuple(regs)),
                           objective=m[oracle.objective]).with_facts(
        constant_qubits=(), removed_registers=tuple(dict(removed).items()))
