"""Transformations that use reachability: controls only where a reachable walker can tell the difference.

Each keeps the oracle's statevector exactly: a gate is changed only on basis states that carry no
amplitude when it acts.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from qrmc.compile.circuit.cubes import cover, cube_literals
from qrmc.compile.circuit.history import ControlledPrepare
from qrmc.compile.circuit.ir import Coin, CoinGroup, Oracle, PrepareBasis, PrepareState, Sample
from qrmc.compile.circuit.multiplex import ZERO_ANGLE
from .reach import Reach, holds, value_of

__all__ = ["specialize_coins", "specialize_samples", "fuse_first_coin", "specialize_preparations"]


def specialize_coins(oracle: Oracle, reach: Reach) -> Oracle:
    ops = []
    for op, support in zip(oracle.ops, reach.before):
        if isinstance(op, Coin):
            op = _coin(op, support)
            if not op.groups:
                continue  # every reachable voxel has the identity coin
        ops.append(op)
    return oracle.with_ops(ops)


def _coin(op: Coin, support) -> Coin:
    points = {}
    for s in support:
        g = next((i for i, g in enumerate(op.groups) if any(holds(s, c) for c in g.cubes)), None)
        points[value_of(s, op.pos_qubits)] = g
    groups = []
    for i, g in enumerate(op.groups):
        on = [p for p, gi in points.items() if gi == i]
        if not on:
            continue
        off = [p for p, gi in points.items() if gi != i]
        cubes = cover(on, off, len(op.pos_qubits))
        groups.append(CoinGroup(g.coin, g.matrix, tuple(cube_literals(m, v, op.pos_qubits)
                                                        for m, v in cubes)))
    return replace(op, groups=tuple(groups))


def specialize_samples(oracle: Oracle, reach: Reach) -> Oracle:
    """Keep only the control bits that reachable voxels need; a constant angle needs none."""
    ops = []
    for op, support in zip(oracle.ops, reach.before):
        if isinstance(op, Sample):
            op = _sample(op, support)
        ops.append(op)
    return oracle.with_ops(ops)


def _sample(op: Sample, support) -> Sample:
    values = {}
    for s in support:
        p = value_of(s, op.controls)
        values[p] = op.angles[p]
    keep = list(range(len(op.controls)))
    for b in range(len(op.controls)):
        trial = [k for k in keep if k != b]
        if _depends_only_on(values, trial):
            keep = trial
    angles = [0.0] * (1 << len(keep))
    for p, a in values.items():
        angles[sum(((p >> k) & 1) << j for j, k in enumerate(keep))] = a
    return replace(op, controls=tuple(op.controls[k] for k in keep), angles=tuple(angles))


def _depends_only_on(values: dict, bits) -> bool:
    seen = {}
    for p, a in values.items():
        key = tuple((p >> k) & 1 for k in bits)
        if key in seen and abs(seen[key] - a) > ZERO_ANGLE:
            return False
        seen[key] = a
    return True


def fuse_first_coin(oracle: Oracle, reach: Reach) -> Oracle:
    """R then a coin on a single known walker state = one state preparation of the coin's column."""
    ops = list(oracle.ops)
    for i, op in enumerate(ops):
        if isinstance(op, Coin):
            support = reach.before[i]
            if len(support) != 1:
                break
            (state,) = support
            group = next((g for g in op.groups if any(holds(state, c) for c in g.cubes)), None)
            prep = next((j for j in range(i) if isinstance(ops[j], PrepareBasis)
                         and ops[j].qubits == op.dir_qubits), None)
            if group is None or prep is None:
                break
            column = group.matrix[:, value_of(state, op.dir_qubits)]
            ops[prep] = PrepareState(op.dir_qubits, np.array(column, complex))
            del ops[i]
            break
        if isinstance(op, (Sample,)):
            break
    return oracle.with_ops(ops)


def specialize_preparations(oracle: Oracle, reach: Reach) -> Oracle:
    """History-walk coins: only reachable control values are cared for; lowering drops the rest."""
    ops = []
    for op, support in zip(oracle.ops, reach.before):
        if isinstance(op, ControlledPrepare):
            op = op.with_care({value_of(s, op.controls) for s in support})
        ops.append(op)
    return oracle.with_ops(ops)
