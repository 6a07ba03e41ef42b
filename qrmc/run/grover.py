"""The Grover operator of amplitude estimation, Q = A S0 A^dagger S_chi, and the circuits Q^k A.

S_chi flips the sign of good states (objective = 1); S0 flips the sign of |0...0>.  With these signs
Q = -(reflection), a global phase that no measurement sees.
"""

from __future__ import annotations

import math

from qiskit import QuantumCircuit
from qiskit.circuit.library import MCPhaseGate

from qrmc.errors import InputError

__all__ = ["diluted_oracle", "grover_operator", "grover_power", "repeat"]


def _reflect_zero(n: int) -> QuantumCircuit:
    qc = QuantumCircuit(n, name="S0")
    qc.x(range(n))
    if n == 1:
        qc.z(0)
    else:
        qc.append(MCPhaseGate(3.141592653589793, n - 1), list(range(n)))
    qc.x(range(n))
    return qc


def grover_operator(a: QuantumCircuit, objective: int) -> QuantumCircuit:
    n = a.num_qubits
    q = QuantumCircuit(n, name="Q")
    q.z(objective)  # S_chi
    q.compose(a.inverse(), inplace=True)
    q.compose(_reflect_zero(n), inplace=True)
    q.compose(a, inplace=True)
    return q


def diluted_oracle(a: QuantumCircuit, objective: int, scale: float, good: int) -> tuple[QuantumCircuit, int]:
    """(A_s, its objective): A, then a rotation of one new qubit controlled by objective = `good`, so
    Pr(new qubit = 1) = scale·a (good = 1) or scale·(1 − a) (good = 0), with A's single call.

    Q^k A_s measures sin²((2k+1)θ_s) with sin²θ_s that diluted amplitude: its branches sit where
    chebae needs them, off those of Q^k A (docs/estimators.md, eighth pass)."""
    if not 0.0 < scale <= 1.0 or good not in (0, 1):
        raise InputError("a diluted oracle needs 0 < scale <= 1 and good in {0, 1}")
    n = a.num_qubits
    out = QuantumCircuit(n + 1, name="A_s")
    out.compose(a, qubits=range(n), inplace=True)
    if not good:
        out.x(objective)
    out.cry(2.0 * math.asin(math.sqrt(scale)), objective, n)
    if not good:
        out.x(objective)
    return out, n


def repeat(qc: QuantumCircuit, times: int) -> QuantumCircuit:
    """qc applied `times` times in a row, flattened (times = 0: the identity on qc's qubits)."""
    out = qc.copy_empty_like()  # the same bits, so qc's instructions can go in as they are
    out.global_phase = qc.global_phase * times
    # _append, Qiskit's unchecked fast path, of instructions read out once: compose re-reads (and
    # re-creates) every instruction each time, 6× slower for the unitary blocks of prepare_repeated
    insts = list(qc.data) if times else []
    for _ in range(times):
        for inst in insts:
            out._append(inst)
    return out


def grover_power(a: QuantumCircuit, objective: int, k: int) -> QuantumCircuit:
    """Q^k A, flattened (no nested gates), for simulators and for emission as QASM."""
    if k < 0:
        raise InputError("the Grover power k must be >= 0")
    return a.compose(repeat(grover_operator(a, objective), k)) if k else a.copy()
