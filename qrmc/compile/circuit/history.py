"""C of the history walk: a state preparation into a fresh register, controlled by the walker's state.

For control value c (voxel bits and the previous direction register), the targets go from |0> to
sum_v amplitudes[c, v] |v> (real, >= 0).  Lowered as Mottonen et al.'s tree of multiplexed RY: target
bit b (highest first) is rotated by 2 atan2(n1, n0), uniformly controlled by the controls and the
target bits above b.  Control values no reachable walker has (`care`) and branches of zero amplitude are
don't-cares, so each rotation keeps only the control bits it needs.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from qiskit import QuantumCircuit

from .multiplex import ZERO_ANGLE, multiplexed_rotation

__all__ = ["ControlledPrepare", "lower_controlled_prepare", "rotation_tables", "reduce_controls"]

AMP_TOL = 1e-12


@dataclass(frozen=True, eq=False)
class ControlledPrepare:
    """|c>|0> -> |c> sum_v amplitudes[c, v] |v> on `targets` (bit b of v on targets[b]).

    With `absorb`, the top target qubit is an absorption flag: a walker with it set is dead (no path
    term reads it), so analyses may forget it.  `care`: the control values that can carry amplitude
    (None: all).
    """

    step: int
    targets: tuple[int, ...]
    controls: tuple[int, ...]
    amplitudes: np.ndarray  # (2**len(controls), 2**len(targets)), real >= 0, unit rows
    absorb: bool = False
    care: frozenset | None = None
    inverse: bool = False  # the adjoint (the Szegedy walk's U^dagger); reachability does not model it

    def operands(self) -> tuple[int, ...]:
        return self.targets + self.controls

    def remap(self, m: dict) -> ControlledPrepare:
        return replace(self, targets=tuple(m[q] for q in self.targets),
                       controls=tuple(m[q] for q in self.controls))

    def with_care(self, care) -> ControlledPrepare:
        return replace(self, care=frozenset(care))


def rotation_tables(op: ControlledPrepare):
    """For each target bit b, highest first: (b, angles, cared) over controls + targets[b+1:]."""
    amps = np.asarray(op.amplitudes, float)
    nc, nt = len(op.controls), len(op.targets)
    care = np.ones(1 << nc, bool)
    if op.care is not None:
        care[:] = False
        care[list(op.care)] = True
    out = []
    for b in reversed(range(nt)):
        high = nt - 1 - b  # target bits above b
        # amps[c, v]: group v by (v >> (b+1)) = h, split on bit b
        block = amps.reshape(1 << nc, 1 << high, 2, 1 << b)
        n0 = np.sqrt(np.sum(block[:, :, 0, :] ** 2, axis=-1))
        n1 = np.sqrt(np.sum(block[:, :, 1, :] ** 2, axis=-1))
        theta = 2 * np.arctan2(n1, n0)  # (c, h)
        cared = care[:, None] & (n0 ** 2 + n1 ** 2 > AMP_TOL ** 2)
        # index = c | h << nc: controls first, then the higher target bits
        out.append((b, theta.T.reshape(-1), cared.T.reshape(-1)))
    return out


def reduce_controls(angles: np.ndarray, cared: np.ndarray, nbits: int) -> tuple[list[int], np.ndarray]:
    """(kept control bit positions, angles over them): drop every bit the cared angles do not depend on."""
    idx = np.flatnonzero(cared)
    vals = angles[idx]
    keep = list(range(nbits))
    tol = ZERO_ANGLE * max(1.0, float(np.abs(vals).max(initial=0.0)))
    for bit in range(nbits):
        trial = [k for k in keep if k != bit]
        key = np.zeros(len(idx), np.int64)
        for j, k in enumerate(trial):
            key |= ((idx >> k) & 1) << j
        order = np.argsort(key, kind="stable")
        ks, vs = key[order], vals[order]
        first = np.r_[True, ks[1:] != ks[:-1]]
        ref = np.maximum.accumulate(np.where(first, np.arange(len(ks)), 0))
        if np.all(np.abs(vs - vs[ref]) <= tol):
            keep = trial
    reduced = np.zeros(1 << len(keep))
    key = np.zeros(len(idx), np.int64)
    for j, k in enumerate(keep):
        key |= ((idx >> k) & 1) << j
    reduced[key] = vals
    return keep, reduced


def lower_controlled_prepare(qc: QuantumCircuit, op: ControlledPrepare) -> None:
    sub = QuantumCircuit(qc.num_qubits) if op.inverse else qc
    for b, angles, cared in rotation_tables(op):
        wires = list(op.controls) + list(op.targets[b + 1:])
        keep, reduced = reduce_controls(angles, cared, len(wires))
        multiplexed_rotation(sub, "y", op.targets[b], [wires[k] for k in keep], reduced)
    if op.inverse:
        qc.compose(sub.inverse(), inplace=True)

