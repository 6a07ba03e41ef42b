"""Profiles: what an emitted file may contain.

- compact:  the lowered circuit as is; multi-controlled X/Z as `ctrl @` / `negctrl @` modifiers.
- portable: no modifiers, only the built-in U and cx: decomposed by the Qiskit transpiler
  (optimization level 1), so it is also exactly what the {cx, u} statistics count.
Targets name the gates: `openqasm` uses stdgates.inc, `braket` Amazon Braket's built-in names.
"""

from __future__ import annotations

from qiskit import QuantumCircuit, transpile

__all__ = ["PROFILES", "for_profile", "decompose_cx_u"]

PROFILES = ("compact", "portable")


def decompose_cx_u(qc: QuantumCircuit) -> QuantumCircuit:
    return transpile(qc, basis_gates=["cx", "u"], optimization_level=1)


def for_profile(qc: QuantumCircuit, profile: str) -> QuantumCircuit:
    if profile == "compact":
        return qc
    if profile == "portable":
        return decompose_cx_u(qc)
    raise ValueError(f"unknown profile {profile!r}; expected one of {PROFILES}")
