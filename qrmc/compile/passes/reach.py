"""Analysis: which walker basis states (position, direction) can carry amplitude before each op.

The support is propagated classically through R, C and S: a coin sends w to every w' with a nonzero
matrix entry, a shift adds its offset.  It is a superset of the true support (interference may cancel
more), which is all the specialising passes need.  Shifts that cross the grid edge are recorded.

The support depends only on the walker ops (R, C, S), so a `memo` dict shared by oracles that differ
elsewhere (the three channels of a pixel, or an oracle before and after a pass that only touched
samples) computes it once.  Within one memo a coin index must name one matrix (true within a scene).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from qrmc.compile.circuit.history import ControlledPrepare
from qrmc.compile.circuit.ir import Coin, Oracle, PrepareBasis, PrepareUniform, Shift, TraceShift

__all__ = ["Reach", "reachability", "value_of", "holds"]

WALKER = ("x", "y", "z", "dir")
WALKER_PREFIXES = ("dir", "ab")  # the history walk's dir1..dirs and absorption flags ab1..abs


def _is_walker(name: str) -> bool:
    return name in WALKER or any(name.startswith(p) and name[len(p):].isdigit() for p in WALKER_PREFIXES)


def value_of(state: int, qubits) -> int:
    return sum(((state >> q) & 1) << b for b, q in enumerate(qubits))


def _with_value(state: int, qubits, value: int) -> int:
    for b, q in enumerate(qubits):
        state = (state & ~(1 << q)) | (((value >> b) & 1) << q)
    return state


def holds(state: int, cube) -> bool:
    return all(((state >> q) & 1) == bit for q, bit in cube)


@dataclass(frozen=True)
class Reach:
    before: tuple[frozenset, ...]  # support before op i (walker qubits only)
    final: frozenset  # support after the last op
    leaks: tuple[tuple[int, int, int], ...]  # (op index, state, axis) of shifts leaving the grid


def _walker_key(op, walker):
    """What of `op` the support depends on; None for ops that leave it alone."""
    if isinstance(op, PrepareBasis) and set(op.qubits) <= walker:
        return ("B", op.qubits, op.value)
    if isinstance(op, PrepareUniform) and set(op.qubits) <= walker:
        return ("U", op.qubits, op.count)
    if isinstance(op, Coin):
        return ("C", op.dir_qubits, tuple((g.coin, g.cubes) for g in op.groups))
    if isinstance(op, Shift):
        return ("S", op.axes, op.dir_qubits, op.offsets)
    if isinstance(op, TraceShift):
        return ("T", op.pos_qubits, op.dir_qubits, op.swaps)
    if isinstance(op, ControlledPrepare):
        return ("P", op.targets, op.controls, op.absorb, op.amplitudes.shape, op.amplitudes.tobytes())
    return None


def reachability(oracle: Oracle, memo: dict | None = None) -> Reach:
    walker = {q for r in oracle.layout.registers if _is_walker(r.name) for q in r.qubits}
    keys = [_walker_key(op, walker) for op in oracle.ops]
    moving = [i for i, k in enumerate(keys) if k is not None]
    key = (frozenset(walker), tuple(keys[i] for i in moving))
    if memo is not None and key in memo:
        after, leaks = memo[key]
    else:
        after, leaks = _propagate([oracle.ops[i] for i in moving])
        if memo is not None:
            memo[key] = (after, leaks)
    before, k = [], 0
    for i, kk in enumerate(keys):  # support before op i = after the walker ops ahead of it
        before.append(after[k])
        if kk is not None:
            k += 1
    return Reach(tuple(before), after[-1], tuple((moving[j], s, a) for j, s, a in leaks))


def _propagate(ops):
    """Supports after 0, 1, ... len(ops) walker ops, and leaks as (walker-op index, state, axis)."""
    support = {0}
    after, leaks = [frozenset(support)], []
    for j, op in enumerate(ops):
        if isinstance(op, PrepareBasis):
            support = {_with_value(s, op.qubits, op.value) for s in support}
        elif isinstance(op, PrepareUniform):
            support = {_with_value(s, op.qubits, v) for s in support for v in range(op.count)}
        elif isinstance(op, Coin):
            support = _coin(op, support)
        elif isinstance(op, TraceShift):
            support = {_trace(op, s) for s in support}
        elif isinstance(op, ControlledPrepare):
            support = _prepare(op, support)
        else:
            support = _shift(op, support, j, leaks)
        after.append(frozenset(support))
    return tuple(after), tuple(leaks)


def _coin(op: Coin, support):
    out = set()
    for s in support:
        w = value_of(s, op.dir_qubits)
        group = next((g for g in op.groups if any(holds(s, c) for c in g.cubes)), None)
        if group is None:
            out.add(s)
            continue
        for w2 in np.flatnonzero(np.abs(group.matrix[:, w]) > 1e-12):
            out.add(_with_value(s, op.dir_qubits, int(w2)))
    return out


def _shift(op: Shift, support, index, leaks):
    out = set()
    for s in support:
        w = value_of(s, op.dir_qubits)
        for a, (axis, offsets) in enumerate(zip(op.axes, op.offsets)):
            v = value_of(s, axis) + offsets[w]
            if not 0 <= v < 1 << len(axis):
                leaks.append((index, s, a))
            s = _with_value(s, axis, v % (1 << len(axis)))
        out.add(s)
    return out


def _trace(op: TraceShift, state: int) -> int:
    """The basis state after the transpositions' gates, simulated exactly."""
    for sw in op.swaps:
        j = op.pos_qubits[sw.pivot]
        others = [op.pos_qubits[k] for k in range(len(op.pos_qubits)) if k != sw.pivot and (sw.a ^ sw.b) >> k & 1]
        flip = sum(1 << q for q in others)
        if state >> j & 1:
            state ^= flip
        if holds(state, sw.controls):
            state ^= 1 << j
        if state >> j & 1:
            state ^= flip
    return state


def _prepare(op: ControlledPrepare, support):
    """Targets start at 0; every nonzero amplitude is reachable.  Absorbed walkers are dropped: no
    path term reads them, so nothing later can change Pr(out = 1) through them."""
    out = set()
    flag = len(op.targets) - 1 if op.absorb else None
    for s in support:
        row = op.amplitudes[value_of(s, op.controls)]
        for v in np.flatnonzero(np.abs(row) > 1e-12):
            if flag is not None and v >> flag & 1:
                continue
            out.add(_with_value(s, op.targets, int(v)))
    return out
