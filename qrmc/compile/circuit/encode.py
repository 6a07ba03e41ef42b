"""M: amplitude-encode a voxel value L into a sample qubit, RY(2 asin sqrt L) controlled by position."""

from __future__ import annotations

import math

import numpy as np
from qiskit import QuantumCircuit

from .ir import Sample
from .multiplex import multiplexed_rotation

__all__ = ["sample_angle", "lower_sample"]


def sample_angle(value: float) -> float:
    """2*asin(sqrt(L)); exact 0 and pi at the ends, never NaN."""
    v = min(1.0, max(0.0, float(value)))
    if v == 0.0:
        return 0.0
    if v == 1.0:
        return math.pi
    return 2.0 * math.asin(math.sqrt(v))


def lower_sample(qc: QuantumCircuit, op: Sample) -> None:
    multiplexed_rotation(qc, "y", op.target, op.controls, np.asarray(op.angles))
