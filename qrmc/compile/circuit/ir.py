"""The oracle IR: an inert list of operations, one class per gate family, over numbered qubits.

Passes rewrite it; `lower.py` turns it into a Qiskit circuit.  Qubit numbers are Qiskit indices
(little-endian: bit b of a register value lives on the register's b-th qubit).  Every op declares its
qubit operands: `qubits()` lists them and `remap(m)` renames them, so no pass guesses which fields are
qubits.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

__all__ = ["Register", "Layout", "Literal", "Cube", "PrepareBasis", "PrepareUniform", "CoinGroup",
           "PrepareState", "Coin", "Shift", "Transposition", "TraceShift", "Sample", "PathTerm", "Oracle",
           "OracleFacts", "Op"]

Literal = tuple[int, int]  # (qubit, required bit)
Cube = tuple[Literal, ...]  # conjunction of literals; () is always true


def _map(m: dict, qubits) -> tuple[int, ...]:
    return tuple(m[q] for q in qubits)


def _map_cube(m: dict, cube: Cube) -> Cube:
    return tuple((m[q], b) for q, b in cube)


@dataclass(frozen=True)
class Register:
    name: str
    qubits: tuple[int, ...]


@dataclass(frozen=True)
class Layout:
    registers: tuple[Register, ...]

    @property
    def num_qubits(self) -> int:
        return sum(len(r.qubits) for r in self.registers)

    def __getitem__(self, name: str) -> Register:
        for r in self.registers:
            if r.name == name:
                return r
        raise KeyError(name)

    def __contains__(self, name: str) -> bool:
        return any(r.name == name for r in self.registers)

    def to_dict(self) -> dict:
        return {r.name: list(r.qubits) for r in self.registers}


@dataclass(frozen=True)
class PrepareBasis:
    """R: X on the qubits whose bit in `value` is 1."""

    qubits: tuple[int, ...]
    value: int

    def operands(self) -> tuple[int, ...]:
        return tuple(q for b, q in enumerate(self.qubits) if self.value >> b & 1)  # X gates only

    def remap(self, m: dict) -> PrepareBasis:
        return replace(self, qubits=_map(m, self.qubits))


@dataclass(frozen=True)
class PrepareUniform:
    """R / P: the uniform superposition over basis states 0..count-1 of `qubits`."""

    qubits: tuple[int, ...]
    count: int

    def operands(self) -> tuple[int, ...]:
        return self.qubits

    def remap(self, m: dict) -> PrepareUniform:
        return replace(self, qubits=_map(m, self.qubits))


@dataclass(frozen=True, eq=False)
class CoinGroup:
    """One distinct coin matrix and the position cubes (disjoint on cared-for positions) it acts on."""

    coin: int
    matrix: np.ndarray  # 2**len(dir) square, Hermitian unitary
    cubes: tuple[Cube, ...]

    def remap(self, m: dict) -> CoinGroup:
        return CoinGroup(self.coin, self.matrix, tuple(_map_cube(m, c) for c in self.cubes))


@dataclass(frozen=True)
class Coin:
    """C: sum_x |x><x| (x) C_x, as groups of positions sharing one coin; absent positions: identity."""

    step: int
    dir_qubits: tuple[int, ...]
    pos_qubits: tuple[int, ...]  # the voxel bits the cubes range over
    groups: tuple[CoinGroup, ...]

    def operands(self) -> tuple[int, ...]:
        controls = {q for g in self.groups for c in g.cubes for q, _ in c}
        return self.dir_qubits + tuple(sorted(controls - set(self.dir_qubits)))

    def remap(self, m: dict) -> Coin:
        # pos_qubits name what cubes may range over; untouched ones may have been dropped
        return replace(self, dir_qubits=_map(m, self.dir_qubits),
                       pos_qubits=tuple(m[q] for q in self.pos_qubits if q in m),
                       groups=tuple(g.remap(m) for g in self.groups))


@dataclass(frozen=True)
class Shift:
    """S: for each axis, x_axis += offsets[axis][w] (mod 2**len(axis)) controlled by the direction w."""

    step: int
    axes: tuple[tuple[int, ...], ...]
    dir_qubits: tuple[int, ...]
    offsets: tuple[tuple[int, ...], ...]  # [axis][direction basis state], in register units

    def operands(self) -> tuple[int, ...]:
        moved = tuple(q for axis, off in zip(self.axes, self.offsets) if any(off) for q in axis)
        return moved + (self.dir_qubits if moved else ())

    def remap(self, m: dict) -> Shift:
        moving = [(a, o) for a, o in zip(self.axes, self.offsets) if any(o)]  # others lower to nothing
        return replace(self, axes=tuple(_map(m, a) for a, _ in moving),
                       offsets=tuple(o for _, o in moving),
                       dir_qubits=_map(m, self.dir_qubits) if moving else ())


@dataclass(frozen=True)
class Transposition:
    """Swap position values a and b (over TraceShift.pos_qubits) where `controls` hold.

    Lowered as CX(pivot -> k) for every other bit k where a and b differ, an X on the pivot under
    `controls`, and the CXs again; `controls` (position bits but the pivot, and direction bits) select
    the pair among the states that can carry amplitude, in the frame of those CXs.
    """

    a: int
    b: int
    pivot: int  # index into pos_qubits
    controls: Cube


@dataclass(frozen=True)
class TraceShift:
    """S in `shift: trace`: the partial permutation (position, direction) -> (next surface hit, direction)
    on the walker states that can carry amplitude, as a sequence of controlled transpositions."""

    step: int
    pos_qubits: tuple[int, ...]  # the axes' qubits, x first: the position value is their concatenation
    dir_qubits: tuple[int, ...]
    swaps: tuple[Transposition, ...]

    def operands(self) -> tuple[int, ...]:
        if not self.swaps:
            return ()
        return self.pos_qubits + tuple(q for q in self.dir_qubits
                                       if any(q == c for s in self.swaps for c, _ in s.controls))

    def remap(self, m: dict) -> TraceShift:
        if not self.swaps:
            return replace(self, pos_qubits=(), dir_qubits=())
        return replace(self, pos_qubits=_map(m, self.pos_qubits),
                       dir_qubits=tuple(m[q] for q in self.dir_qubits if q in m),
                       swaps=tuple(replace(s, controls=_map_cube(m, s.controls)) for s in self.swaps))


@dataclass(frozen=True)
class Sample:
    """M: RY(angles[c]) on `target` where c is the value of `controls` (bit b on controls[b])."""

    step: int
    kind: str  # "le" or "lr"
    target: int
    controls: tuple[int, ...]
    angles: tuple[float, ...]

    def operands(self) -> tuple[int, ...]:
        return (self.target,) + self.controls

    def remap(self, m: dict) -> Sample:
        return replace(self, target=m[self.target], controls=_map(m, self.controls))


@dataclass(frozen=True, eq=False)
class PrepareState:
    """R fused with a first coin: prepare `amplitudes` (index = value of `qubits`) from |0...0>."""

    qubits: tuple[int, ...]
    amplitudes: np.ndarray

    def operands(self) -> tuple[int, ...]:
        return self.qubits

    def remap(self, m: dict) -> PrepareState:
        return PrepareState(_map(m, self.qubits), self.amplitudes)


@dataclass(frozen=True)
class PathTerm:
    """P: one term of the path sum, an X on `target` controlled by every literal."""

    target: int
    controls: Cube

    def operands(self) -> tuple[int, ...]:
        return (self.target,) + tuple(q for q, _ in self.controls)

    def remap(self, m: dict) -> PathTerm:
        return PathTerm(m[self.target], _map_cube(m, self.controls))


Op = PrepareBasis | PrepareUniform | PrepareState | Coin | Shift | TraceShift | Sample | PathTerm


@dataclass(frozen=True)
class OracleFacts:
    """What passes established about an oracle, for the file header and the manifest."""

    constant_qubits: tuple[tuple[int, int], ...] = ()  # (qubit, constant bit) of folded samples
    removed_registers: tuple[tuple[str, int | str], ...] = ()  # (register, constant 0 / 1, or "unused")
    trivially_zero: bool = False  # no path term left: Pr(out = 1) = 0 exactly, empty circuit
    passes_run: tuple[str, ...] = ()


@dataclass(frozen=True)
class Oracle:
    layout: Layout
    ops: tuple
    objective: int
    steps: int
    facts: OracleFacts = field(default_factory=OracleFacts)

    def with_ops(self, ops, **changes) -> Oracle:
        return replace(self, ops=tuple(ops), **changes)

    def with_facts(self, **changes) -> Oracle:
        return replace(self, facts=replace(self.facts, **changes))
