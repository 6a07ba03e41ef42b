"""Oracle assembly: O = P (S C M)^s R for one pixel and channel, straight from the walk model.

Qubit order (Qiskit indices, little-endian inside each register): x, y[, z] position axes (fraction
bits first), dir, le1..les, lr1..lr(s-1), step, out.  docs/circuits.md spells out the contract.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from qrmc.compile.walk.walk_model import Pixel, WalkModel
from .cubes import cover, cube_literals
from .ir import (Coin, CoinGroup, Layout, Oracle, PathTerm, PrepareBasis, PrepareUniform, Register,
                 Sample, Shift)
from .encode import sample_angle

__all__ = ["assemble", "make_layout", "voxel_qubits", "voxel_point", "AXES"]

AXES = ("x", "y", "z")


def make_layout(model: WalkModel) -> Layout:
    scene, table, s = model.scene, model.table, model.steps
    regs, nxt = [], 0

    def add(name, width):
        nonlocal nxt
        regs.append(Register(name, tuple(range(nxt, nxt + width))))
        nxt += width

    for a, size in enumerate(scene.size):
        add(AXES[a], int(math.log2(size)) + table.fraction_bits)
    add("dir", table.bits)
    for i in range(1, s + 1):
        add(f"le{i}", 1)
    for i in range(1, s):
        add(f"lr{i}", 1)
    if s > 1:
        add("step", max(1, math.ceil(math.log2(s))))
    add("out", 1)
    return Layout(tuple(regs))


def voxel_qubits(model: WalkModel, layout: Layout) -> tuple[int, ...]:
    """The integer (voxel-index) bits of the position, x axis first: what M and C are controlled by."""
    f = model.table.fraction_bits
    return tuple(q for a in range(model.scene.dims) for q in layout[AXES[a]].qubits[f:])


def voxel_point(model: WalkModel, cell) -> int:
    """A voxel as the value of `voxel_qubits`."""
    point, shift = 0, 0
    for c, size in zip(cell, model.scene.size):
        point |= c << shift
        shift += int(math.log2(size))
    return point


def _all_cells(model: WalkModel):
    return list(itertools.product(*(range(s) for s in model.scene.size)))


_GROUPS: dict = {}  # (id(model), vq, grouped) -> groups: one cube cover per scene, not per pixel


def _coin_groups(model: WalkModel, vq, grouped: bool) -> tuple[CoinGroup, ...]:
    key = (id(model), tuple(vq), grouped)
    if key not in _GROUPS or _GROUPS[key][0] is not model:
        _GROUPS.clear()
        _GROUPS[key] = (model, _coin_groups_uncached(model, vq, grouped))
    return _GROUPS[key][1]


def _coin_groups_uncached(model: WalkModel, vq, grouped: bool) -> tuple[CoinGroup, ...]:
    cells = _all_cells(model)
    nbits = len(vq)
    dim = 1 << model.table.bits
    groups = []
    for c, mat in enumerate(model.coins):
        full = np.eye(dim, dtype=complex)
        full[:len(mat), :len(mat)] = mat
        on = [voxel_point(model, x) for x in cells if model.coin_of[x] == c]
        if grouped:
            off = [voxel_point(model, x) for x in cells if model.coin_of[x] != c]
            cubes = cover(on, off, nbits)
        else:
            cubes = [((1 << nbits) - 1, p) for p in on]
        groups.append(CoinGroup(c, full, tuple(cube_literals(m, v, vq) for m, v in cubes)))
    return tuple(groups)


def _angles(model: WalkModel, values: np.ndarray) -> tuple[float, ...]:
    angles = [0.0] * (1 << sum(int(math.log2(s)) for s in model.scene.size))
    for cell in _all_cells(model):
        angles[voxel_point(model, cell)] = sample_angle(values[cell])
    return tuple(angles)


def assemble(model: WalkModel, pixel: Pixel, channel: int, *, grouped: bool = True) -> Oracle:
    """The oracle with no scene-specific skipping beyond coin grouping (passes do the rest)."""
    layout = make_layout(model)
    table, s = model.table, model.steps
    dims = model.scene.dims
    axes = tuple(layout[AXES[a]].qubits for a in range(dims))
    dirq = layout["dir"].qubits
    vq = voxel_qubits(model, layout)
    ops = []
    for a, value in enumerate(model.start_position(pixel.cell)):
        ops.append(PrepareBasis(axes[a], value))
    if pixel.kind == "air":
        ops.append(PrepareUniform(dirq, table.count))
    else:
        ops.append(PrepareBasis(dirq, pixel.direction))
    groups = _coin_groups(model, vq, grouped)
    dim = 1 << table.bits
    offsets = tuple(tuple(int(table.shifts[w, a]) if w < table.count else 0 for w in range(dim))
                    for a in range(dims))
    le_angles = _angles(model, model.le[..., channel])
    lr_angles = _angles(model, model.lr[..., channel])
    for i in range(1, s + 1):
        ops.append(Coin(i, dirq, vq, groups))
        ops.append(Shift(i, axes, dirq, offsets))
        ops.append(Sample(i, "le", layout[f"le{i}"].qubits[0], vq, le_angles))
        if i < s:
            ops.append(Sample(i, "lr", layout[f"lr{i}"].qubits[0], vq, lr_angles))
    out = layout["out"].qubits[0]
    if s > 1:
        stepq = layout["step"].qubits
        ops.append(PrepareUniform(stepq, s))
    for i in range(1, s + 1):
        lits = [(layout[f"le{i}"].qubits[0], 1)] + [(layout[f"lr{k}"].qubits[0], 1) for k in range(1, i)]
        if s > 1:
            lits += [(q, (i - 1) >> b & 1) for b, q in enumerate(stepq)]
        ops.append(PathTerm(out, tuple(lits)))
    return Oracle(layout=layout, ops=tuple(ops), objective=out, steps=s)
