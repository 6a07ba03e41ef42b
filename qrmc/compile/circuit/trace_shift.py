"""S for `shift: trace`: jump to the next surface along the direction, as controlled transpositions.

The classical walk from the pixel gives, before each step, the walker states (position, direction) that
can carry amplitude; on them the step is the partial injection (p, w) -> (advance(p, w), w), with the
walkers that leave through a wall, enter an interior or collide parked in unused air states
(compile/walk/trace_walk.py, the absorbing rule).  For each direction it is completed to a permutation
of the positions it touches (images outside the support map back to sources outside the image), split
into cycles and each cycle into transpositions.  A transposition of position values a and b is three
layers: CX from a pivot bit j (where a and b differ) onto the other differing bits, which turns the pair
into two states that differ in bit j alone; an X on bit j controlled by the fewest position and
direction bits that single that pair out among the other states of the support (a cube cover with
everything else as don't-care, compile/circuit/cubes.py); the CXs again.
"""

from __future__ import annotations

from qiskit import QuantumCircuit

from qrmc.compile.walk.trace_walk import trace_walk
from .cubes import cover, cube_literals
from .ir import TraceShift, Transposition
from .pathsum import controlled_x

__all__ = ["walker_supports", "trace_shift_ops", "lower_trace_shift", "position_value"]

AXES = ("x", "y", "z")


def position_value(pos, widths) -> int:
    value, off = 0, 0
    for p, w in zip(pos, widths):
        value |= int(p) << off
        off += w
    return value


def walker_supports(model, pixel):
    """[(support before step i's shift, {(p, w): (q, w)})] for i = 1..s: the live jumps and the absorbed
    walkers' parkings (walk/trace_walk.py).  InputError for an open boundary."""
    return [(st.support, st.moves) for st in trace_walk(model, pixel)]


def _transpositions(moves: dict, widths) -> list[tuple[int, int, int]]:
    """(w, a, b) swaps that realise the moves, in order (position values)."""
    by_dir: dict[int, dict[int, int]] = {}
    for (p, w), (q, _) in moves.items():
        a, b = position_value(p, widths), position_value(q, widths)
        if a != b:
            by_dir.setdefault(w, {})[a] = b
    swaps = []
    for w in sorted(by_dir):
        f = by_dir[w]
        if len(set(f.values())) != len(f):  # cannot happen (compile/walk/shifts.py); a guard, not a branch
            raise AssertionError(f"trace step is not injective for direction {w}")
        perm = dict(f)
        perm.update(zip(sorted(set(f.values()) - set(f)), sorted(set(f) - set(f.values()))))
        seen = set()
        for c0 in sorted(perm):
            if c0 in seen:
                continue
            cycle, c = [], c0
            while c not in seen:
                seen.add(c)
                cycle.append(c)
                c = perm[c]
            # (c0 c1)(c0 c2)...(c0 c_{L-1}), applied left to right, sends c_i to c_{i+1}
            swaps.extend((w, cycle[0], ci) for ci in cycle[1:])
    return swaps


def _synthesize(support: frozenset, moves: dict, widths, dir_bits: int, pos_qubits, dir_qubits):
    npos = sum(widths)
    cur = {(position_value(p, widths), w) for p, w in support}
    out = []
    for w, a, b in _transpositions(moves, widths):
        diff = a ^ b
        j = (diff & -diff).bit_length() - 1
        rest = diff & ~(1 << j)

        def frame(x):  # the CX layer: flip `rest` where bit j is 1
            return x ^ rest if x >> j & 1 else x

        def point(x, d):  # position bits but j, then the direction bits
            low, high = x & ((1 << j) - 1), x >> (j + 1)
            return low | high << j | d << (npos - 1)

        pair = {(a, w), (b, w)}
        on = [point(frame(a), w)]
        off = {point(frame(x), d) for x, d in cur if (x, d) not in pair}
        (mask, value), = cover(on, off, npos - 1 + dir_bits)
        qubits = [q for i, q in enumerate(pos_qubits) if i != j] + list(dir_qubits)
        out.append(Transposition(a, b, j, cube_literals(mask, value, qubits)))
        cur = {((b if x == a else a if x == b else x), d) if d == w else (x, d) for x, d in cur}
    return tuple(out)


def trace_shift_ops(model, pixel, layout, dir_registers=None) -> list[TraceShift]:
    """One TraceShift per step for this pixel's walker; step i reads dir_registers[i - 1] (the coined
    walk's one `dir` register by default, the history walk's dir_i)."""
    dims = model.scene.dims
    pos_qubits = tuple(q for a in range(dims) for q in layout[AXES[a]].qubits)
    widths = [len(layout[AXES[a]].qubits) for a in range(dims)]
    ops = []
    for step, (support, moves) in enumerate(walker_supports(model, pixel), start=1):
        dirq = dir_registers[step - 1] if dir_registers else layout["dir"].qubits
        swaps = _synthesize(support, moves, widths, len(dirq), pos_qubits, dirq)
        ops.append(TraceShift(step, pos_qubits, dirq, swaps))
    return ops


def lower_trace_shift(qc: QuantumCircuit, op: TraceShift) -> None:
    for s in op.swaps:
        j = op.pos_qubits[s.pivot]
        others = [op.pos_qubits[k] for k in range(len(op.pos_qubits)) if k != s.pivot and (s.a ^ s.b) >> k & 1]
        for q in others:
            qc.cx(j, q)
        controlled_x(qc, j, s.controls)
        for q in reversed(others):
            qc.cx(j, q)

