"""Uniformly controlled rotations and diagonals (Mottonen et al. 2004), the workhorse of M, C and S.

A k-controlled multiplexed rotation costs at most 2**k CX; runs of zero angles merge their CX.
"""

from __future__ import annotations

import numpy as np
from qiskit import QuantumCircuit

__all__ = ["multiplexed_rotation", "diagonal", "ZERO_ANGLE"]

ZERO_ANGLE = 1e-14


def _gray(j: int) -> int:
    return j ^ (j >> 1)


def _rotate(qc: QuantumCircuit, axis: str, theta: float, target: int) -> None:
    (qc.ry if axis == "y" else qc.rz)(theta, target)


def multiplexed_rotation(qc: QuantumCircuit, axis: str, target: int, controls, angles) -> None:
    """Apply R_axis(angles[c]) to `target`, c = value of `controls` (bit b on controls[b])."""
    alpha = np.asarray(angles, float)
    k = len(controls)
    n = 1 << k
    assert alpha.shape == (n,)
    tol = ZERO_ANGLE * max(1.0, float(np.abs(alpha).max(initial=0.0)))
    if k == 0:
        if abs(alpha[0]) > tol:
            _rotate(qc, axis, float(alpha[0]), target)
        return
    gray = np.array([_gray(j) for j in range(n)])
    parity = np.array([[bin(i & g).count("1") & 1 for g in gray] for i in range(n)])
    theta = ((1 - 2 * parity).T @ alpha) / n  # theta_j = 2^-k sum_i (-1)^{i.g_j} alpha_i
    pending = 0  # CX commute with each other on a shared target: merge across zero angles
    for j in range(n):
        if abs(theta[j]) > tol:
            _flush(qc, controls, target, pending)
            pending = 0
            _rotate(qc, axis, float(theta[j]), target)
        pending ^= gray[j] ^ gray[(j + 1) % n]
    _flush(qc, controls, target, pending)


def _flush(qc: QuantumCircuit, controls, target: int, mask: int) -> None:
    for b, c in enumerate(controls):
        if mask >> b & 1:
            qc.cx(c, target)


def diagonal(qc: QuantumCircuit, qubits, phases) -> None:
    """Apply diag(exp(i*phases[v])) where v is the value of `qubits` (bit b on qubits[b])."""
    phases = np.asarray(phases, float)
    m = len(qubits)
    assert phases.shape == (1 << m,)
    if m == 0:
        qc.global_phase += float(phases[0])
        return
    half = 1 << (m - 1)
    low, high = phases[:half], phases[half:]
    multiplexed_rotation(qc, "z", qubits[-1], qubits[:-1], high - low)
    diagonal(qc, qubits[:-1], (low + high) / 2)
