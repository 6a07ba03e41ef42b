"""Whole-scene checks that need the walk: no walker leaves the grid or enters an interior voxel.

A classical reachability over (position, direction) from every pixel's start, all pixels at once in
numpy, without assembling a circuit.  It looks only at states a walker can be in: x0 after R and x_i
after the i-th shift (i = 1..s).  A direction w' follows w at voxel x when p(w'|w) > 1e-24 there
(|C_x[w', w]|^2 for a coin: the circuit reachability pass's amplitude tolerance; the material's
discretized scattering for the history walk), and the shift is the scene's (march or trace).  The same walk gives each pixel's coin voxels
(x0..x_{s-1}), which the compiler uses as the support of the coin covers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from qrmc.errors import InputError
from qrmc.compile.walk.shifts import advance, surface_mask
from qrmc.compile.walk.trace_walk import trace_walk
from qrmc.compile.walk.walk_model import WalkModel

__all__ = ["check_walks", "walk_support", "WalkSupport", "voxel_field"]

_PROBABILITY_FLOOR = 1e-24  # |C|^2 at the circuit reachability pass's amplitude tolerance, 1e-12


def _transitions(model):
    """p(w'|w) per coin index: the model's scattering matrices, else |C|^2 of its coins."""
    if getattr(model, "transitions", ()):
        return model.transitions
    return [np.abs(np.asarray(c)) ** 2 for c in model.coins]


@dataclass(frozen=True)
class WalkSupport:
    """coin_points[k]: the voxels (as voxel_point values) where walkers of model.pixels[k] meet a coin."""

    coin_points: tuple[frozenset, ...]


def voxel_field(scene, cell) -> tuple[str, int | None]:
    """The scene field (and its line) that gave `cell` its material: the last sphere, else the last box
    holding it, else fill or layers."""
    for sphere in reversed(getattr(scene, "spheres", ())):
        if sphere.holds(cell):
            return sphere.where, sphere.line
    for path, line, lo, hi in reversed(getattr(scene, "boxes", ())):
        if all(a <= c <= b for c, a, b in zip(cell, lo, hi)):
            return path, line
    for key in ("layers", "fill", "boxes"):
        if key in scene.lines:
            return key, scene.lines[key]
    return "layers", None


def _error(model, message, cell) -> InputError:
    field, line = voxel_field(model.scene, cell)
    return InputError(message, file=model.scene.source, field=field, line=line)


def _trace_support(model: WalkModel) -> WalkSupport:
    """`shift: trace`: each pixel's walk with the absorbing rule (walk/trace_walk.py); the coin voxels
    include the air voxels where absorbed walkers are parked (their coin must stay the identity)."""
    bits = [int(np.log2(n)) for n in model.scene.size]
    weights = np.array([1 << sum(bits[:a]) for a in range(model.scene.dims)], dtype=np.int64)
    points = []
    for px in model.pixels:  # step i's support (after its coin) stands where step i's coin acts
        pos = np.array([p for st in trace_walk(model, px) for p, _ in st.support], dtype=np.int64)
        points.append(frozenset(int(v) for v in np.unique((pos >> model.table.fraction_bits) @ weights)))
    return WalkSupport(tuple(points))


def walk_support(model: WalkModel) -> WalkSupport:
    """Check every reachable walker state; raise the first pixel's error as InputError."""
    if model.scene.shift == "trace":
        return _trace_support(model)
    scene, table = model.scene, model.table
    f, d, dims, s = table.fraction_bits, table.count, scene.dims, model.steps
    size = np.asarray(scene.size, dtype=np.int64)
    moves = [np.eye(d, dtype=bool)] + [np.asarray(p)[:d, :d] > _PROBABILITY_FLOOR for p in _transitions(model)]
    moves = np.stack(moves)  # [coin + 1, w', w]
    surface = surface_mask(model)
    interior = surface & (model.coin_of < 0)
    bits = [int(np.log2(n)) for n in scene.size]
    weights = np.array([1 << sum(bits[:a]) for a in range(dims)], dtype=np.int64)
    npix = len(model.pixels)
    errors: dict[int, InputError] = {}

    pid_l, pos_l, w_l = [], [], []
    for k, px in enumerate(model.pixels):
        dirs = np.arange(d) if px.kind == "air" else np.array([px.direction])
        pid_l.append(np.full(len(dirs), k, dtype=np.int64))
        pos_l.append(np.broadcast_to(np.asarray(model.start_position(px.cell), dtype=np.int64), (len(dirs), dims)))
        w_l.append(dirs.astype(np.int64))
    empty = np.zeros(0, dtype=np.int64)
    pid = np.concatenate(pid_l) if pid_l else empty
    pos = np.concatenate(pos_l) if pos_l else np.zeros((0, dims), dtype=np.int64)
    w = np.concatenate(w_l) if w_l else empty
    coin_pairs = []

    def check_interior(step):
        nonlocal pid, pos, w
        vox = pos >> f
        bad = interior[tuple(vox.T)]
        for r in np.flatnonzero(bad):
            k = int(pid[r])
            if k not in errors:
                cell = [int(v) for v in vox[r]]
                errors[k] = _error(model, f"a walker from pixel {list(model.pixels[k].cell)} reaches voxel "
                                   f"{cell} at step {step}, a surface with no air neighbour, so no normal; "
                                   "give it one under 'normals'", tuple(cell))
        keep = ~np.isin(pid, list(errors)) if errors else slice(None)
        pid, pos, w = pid[keep], pos[keep], w[keep]

    check_interior(0)
    for i in range(1, s + 1):
        vox = pos >> f
        coin_pairs.append(np.column_stack([pid, vox @ weights]))
        cid = model.coin_of[tuple(vox.T)] + 1
        src, w2 = np.nonzero(moves[cid, :, w])
        new = advance(model, pos[src], w2, surface)
        out = np.any((new < 0) | (new >= size << f), axis=1)
        for r in np.flatnonzero(out):
            k = int(pid[src[r]])
            if k not in errors:
                cell = [int(v) for v in vox[src[r]]]
                vec = tuple(float(v) for v in table.vectors[w2[r]])
                errors[k] = _error(model, f"open boundary: a walker from pixel {list(model.pixels[k].cell)} "
                                   f"at voxel {cell} moving {vec} leaves the grid at step {i}; close the "
                                   "boundary with surface voxels", tuple(cell))
        pid, pos, w = pid[src[~out]], new[~out], w2[~out].astype(np.int64)
        if errors:
            keep = ~np.isin(pid, list(errors))
            pid, pos, w = pid[keep], pos[keep], w[keep]
        check_interior(i)
        rows = np.unique(np.column_stack([pid, pos, w]), axis=0)
        pid, pos, w = rows[:, 0], rows[:, 1:1 + dims], rows[:, -1]
    if errors:
        raise errors[min(errors)]
    points = [set() for _ in range(npix)]
    if coin_pairs:
        for k, p in np.unique(np.concatenate(coin_pairs), axis=0):
            points[int(k)].add(int(p))
    return WalkSupport(tuple(frozenset(p) for p in points))


def check_walks(model: WalkModel) -> WalkSupport:
    """Raise InputError if a walker can leave the grid or enter an interior voxel; else the support."""
    return walk_support(model)
