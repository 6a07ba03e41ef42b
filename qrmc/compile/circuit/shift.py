"""S: x += v(w) on every axis, controlled by the direction register (Draper's QFT adder).

In the Fourier basis the addition is the phase exp(2 pi i delta(w) k / N): on each Fourier qubit a
direction-multiplexed Rz, with the leftover direction-only phases collected into one diagonal.
"""

from __future__ import annotations

import math

import numpy as np
from qiskit import QuantumCircuit
from qiskit.synthesis import synth_qft_full

from .ir import Shift
from .multiplex import diagonal, multiplexed_rotation

__all__ = ["lower_shift"]


def _wrap(phi: np.ndarray) -> np.ndarray:
    """Phases mod 2 pi into (-pi, pi]: P(phi) is periodic, so exact multiples of 2 pi vanish."""
    out = np.mod(phi + math.pi, 2 * math.pi) - math.pi
    out[np.isclose(out, -math.pi, atol=1e-15)] = math.pi
    out[np.abs(out) < 1e-15] = 0.0
    return out


def lower_shift(qc: QuantumCircuit, op: Shift) -> None:
    dirq = op.dir_qubits
    dir_phase = np.zeros(1 << len(dirq))
    for axis, offsets in zip(op.axes, op.offsets):
        delta = np.asarray(offsets, float)
        if not delta.any():
            continue
        n = len(axis)
        big = 1 << n
        qft = synth_qft_full(n, do_swaps=False)
        qc.compose(qft, qubits=list(axis), inplace=True)
        for j, q in enumerate(axis):
            # without swaps, qubit j holds Fourier bit n-1-j
            phi = _wrap(2 * math.pi * np.mod(delta * (1 << (n - 1 - j)), big) / big)
            if not phi.any():
                continue
            multiplexed_rotation(qc, "z", q, dirq, phi)
            dir_phase += phi / 2
        qc.compose(qft.inverse(), qubits=list(axis), inplace=True)
    if np.any(np.abs(_wrap(dir_phase)) > 0):
        diagonal(qc, dirq, dir_phase)
