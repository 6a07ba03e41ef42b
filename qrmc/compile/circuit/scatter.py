"""C: position-controlled coins.  Each coin is a Hermitian involution C = V D V^H with D = +-1.

Controlling it needs no controlled V: C^cube(C) = V . C^cube(D) . V^H, because V V^H = 1 where the
cube is false.  D flips the phase of direction states 0..r-1 (r = number of -1 eigenvalues), which
splits into at most log2 r multi-controlled Z.  Consecutive groups merge V_a^H V_b into one unitary.
"""

from __future__ import annotations

import numpy as np
from qiskit import QuantumCircuit
from qiskit.circuit.library import ZGate
from qiskit.synthesis import qs_decomposition

from .ir import Coin

__all__ = ["lower_coin", "phase_flip", "eigenbasis", "prefix_cubes"]


def eigenbasis(matrix: np.ndarray) -> tuple[np.ndarray, int]:
    """(V, r): columns of V are eigenvectors, the r with eigenvalue -1 first."""
    herm = (matrix + matrix.conj().T) / 2
    vals, vecs = np.linalg.eigh(herm)
    r = int(np.sum(vals < 0))
    if not np.allclose(vals, np.where(np.arange(len(vals)) < r, -1.0, 1.0), atol=1e-9):
        raise ValueError("coin matrix is not a Hermitian involution")
    return vecs, r


def prefix_cubes(r: int, nbits: int) -> list[tuple[int, int]]:
    """Cubes (mask, value) covering exactly the states 0..r-1 of an nbits register."""
    cubes = []
    for p in reversed(range(nbits + 1)):
        if r >> p & 1:
            mask = ((1 << nbits) - 1) & ~((1 << p) - 1)
            cubes.append((mask, (r >> (p + 1)) << (p + 1)))
    return cubes


def phase_flip(qc: QuantumCircuit, literals) -> None:
    """Multiply by -1 every basis state where all (qubit, bit) literals hold."""
    if not literals:
        qc.global_phase += np.pi
        return
    (target, tbit), rest = literals[-1], literals[:-1]
    if not tbit:
        qc.x(target)
    if not rest:
        qc.z(target)
    else:
        state = "".join(str(b) for _, b in reversed(rest))
        gate = ZGate().control(len(rest), ctrl_state=state, annotated=False)
        qc.append(gate, [q for q, _ in rest] + [target])
    if not tbit:
        qc.x(target)


def _unitary(qc: QuantumCircuit, matrix: np.ndarray, qubits) -> None:
    if np.allclose(matrix, np.eye(len(matrix)), atol=1e-12):
        return
    sub = qs_decomposition(matrix)
    qc.compose(sub, qubits=list(qubits), inplace=True)


def lower_coin(qc: QuantumCircuit, op: Coin) -> None:
    dirq = op.dir_qubits
    nb = len(dirq)
    prev = np.eye(1 << nb, dtype=complex)  # V of the previous group, still to undo
    for group in op.groups:
        vecs, r = eigenbasis(group.matrix)
        if r == 0 or not group.cubes:
            continue
        _unitary(qc, vecs.conj().T @ prev, dirq)
        flips = prefix_cubes(r, nb)
        for cube in group.cubes:
            for mask, value in flips:
                dir_lits = tuple((q, value >> b & 1) for b, q in enumerate(dirq) if mask >> b & 1)
                phase_flip(qc, tuple(cube) + dir_lits)
        prev = vecs
    _unitary(qc, prev, dirq)
