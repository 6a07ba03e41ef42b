"""`shift: trace`'s absorbing rule, and one pixel's walker states step by step.

A traced jump (walk/shifts.py) is not a bounce inside the scene when
  * `wall`: it leaves the grid without crossing air: the walker went out through the wall it stands in
    (an edge or corner voxel's snapped diagonal normal has outgoing directions that point into the wall);
  * `interior`: it stops in a surface voxel with no normal (a solid's interior, entered through a voxel
    corner or behind back faces);
  * `collision`: another walker of the same pixel and step, with the same direction, lands on the same
    state from nearer along the ray.  The farther walker's ray passes the nearer one's start, a surface
    the physical ray would hit, so the nearer is kept.
Such a walker is absorbed: it gathers nothing from then on, as if it had hit a black surface.  The
classical references (exponential, Monte Carlo, the emulated paths) drop it; the circuit parks it.
A walker that crosses air and then leaves the grid found an open boundary: bad input (exit 2, field
`shift`), a hole in the room is more often a mistake than a wish; leaks="absorb" (exploration only,
benchmarks/physical_gap.py) absorbs it too.

Which walkers collide depends on the set of states that can carry amplitude, so it is decided on the
classical support (p(w'|w) > 1e-24 per step, as the reachability pass), which the references use too.

Parking (the circuit).  An absorbed state (p, w) is mapped to an unused state (a, w), a a lattice point of
an emission-free air voxel (coin: identity, Le = 0 in every channel) that no other supported state of the
pixel uses; every later shift leaves it there.  So the shift stays a permutation of the supported states,
no dead walker is mapped back to a live one, and M samples Le = 0 for it at every later step.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from qrmc.errors import InputError
from .shifts import advance, surface_mask, trace_stops

__all__ = ["LIVE", "FATES", "TraceStep", "jump", "trace_walk", "grave_voxel", "state_keys", "absorbed_keys"]

LIVE, WALL, INTERIOR, COLLISION, OPEN = range(5)
FATES = ("live", "wall", "interior", "collision", "open")
COIN_TOL = 1e-12


@dataclass(frozen=True)
class TraceStep:
    support: frozenset  # (position, direction) before the shift: after the coin, parked walkers included
    moves: dict  # (p, w) -> (q, w) for the live and the newly absorbed states (parked ones stay)
    absorbed: dict  # (p, w) -> fate name, for the states absorbed at this step


def jump(model, pid, pos, w, surface=None, stops=None):
    """(new positions, fate per row) of the traced jump of rows (pid, pos, w); pid groups the rows of one
    pixel (collisions are within a pixel).  Rows equal in (pid, pos, w) are one state, not a collision."""
    surface = surface_mask(model) if surface is None else surface
    pos = np.asarray(pos, dtype=np.int64)
    new, crossed = advance(model, pos, w, surface, stops, crossed=True)
    f = model.table.fraction_bits
    fate = np.full(len(new), LIVE, dtype=np.int64)
    inside = np.all((new >= 0) & (new < np.asarray(model.scene.size) << f), axis=1)
    fate[~inside] = np.where(crossed[~inside], OPEN, WALL)
    interior = surface & (model.coin_of < 0)
    fate[inside] = np.where(interior[tuple((new[inside] >> f).T)], INTERIOR, LIVE)
    live = np.flatnonzero(fate == LIVE)
    if model.scene.shift == "trace" and len(live):
        keys = np.column_stack([np.asarray(pid)[live], new[live], np.asarray(w)[live]])
        _, group = np.unique(keys, axis=0, return_inverse=True)
        group = group.reshape(-1)
        dist = np.abs(new[live] - pos[live]).sum(axis=1)  # one lattice line: L1 orders by distance
        nearest = np.full(group.max() + 1, np.iinfo(np.int64).max)
        np.minimum.at(nearest, group, dist)
        fate[live[dist > nearest[group]]] = COLLISION
    return new, fate


def open_boundary(model, pixel, voxel, w, step) -> InputError:
    vec = tuple(float(v) for v in model.table.vectors[w])
    return InputError(
        f"open boundary: a walker from pixel {list(pixel.cell)} at voxel {list(voxel)} moving {vec} crosses "
        f"air and leaves the grid at step {step}; close the boundary with surface voxels",
        file=model.scene.source, field="shift", line=model.scene.lines.get("shift"))


def _coin_step(model, states) -> set:
    """Directions after the coin (coined walk) or the scattering (history walk): p(o|i) > COIN_TOL**2,
    which for a coin is |C| > COIN_TOL."""
    f = model.table.fraction_bits
    out = set()
    for pos, w in states:
        c = int(model.coin_of[tuple(p >> f for p in pos)])
        if c < 0:
            out.add((pos, w))
            continue
        col = np.asarray(model.transitions[c])[:, w]
        out.update((pos, int(w2)) for w2 in np.flatnonzero(col > COIN_TOL ** 2))
    return out


def _grave_cells(model, pixel):
    surface = surface_mask(model)
    quiet = ~surface & (model.coin_of < 0) & np.all(model.le == 0, axis=-1)
    quiet[tuple(pixel.cell)] = False  # the pixel's own start
    return [tuple(int(v) for v in c) for c in np.argwhere(quiet)]


def grave_voxel(model, pixel):
    """An emission-free air voxel where an absorbed sampled path stands from then on (path_samples.py)."""
    cells = _grave_cells(model, pixel)
    if not cells:
        raise InputError("shift: trace absorbed a walker but the scene has no emission-free air voxel to "
                         "park it in", file=model.scene.source, field="shift")
    return cells[0]


def _parking_points(model, pixel):
    """Lattice points of emission-free air voxels: every voxel's centre first, then the other points."""
    f = model.table.fraction_bits
    cells = _grave_cells(model, pixel)
    for cell in cells:
        yield tuple(model.start_position(cell))
    offsets = itertools.product(range(1 << f), repeat=model.scene.dims)
    for off in offsets:
        for cell in cells:
            p = tuple((c << f) + o for c, o in zip(cell, off))
            if p != tuple(model.start_position(cell)):
                yield p


_CACHE: dict = {}


def trace_walk(model, pixel, leaks: str = "refuse") -> tuple[TraceStep, ...]:
    """The pixel's TraceStep for i = 1..s (a superset of the true support, like the reachability pass).
    InputError (field `shift`) for an open boundary unless leaks="absorb"."""
    key = (id(model), pixel, leaks)
    hit = _CACHE.get(key)
    if hit is not None and hit[0] is model:
        return hit[1]
    steps = _trace_walk(model, pixel, leaks)
    if len(_CACHE) > 4096:
        _CACHE.clear()
    _CACHE[key] = (model, steps)
    return steps


def _trace_walk(model, pixel, leaks):
    f = model.table.fraction_bits
    start = tuple(model.start_position(pixel.cell))
    dirs = range(model.table.count) if pixel.kind == "air" else (pixel.direction,)
    states = {(start, int(w)) for w in dirs}
    parked: set = set()
    surface, stops = surface_mask(model), trace_stops(model)
    points = None
    free: dict = {}  # direction -> parking points not yet taken
    out = []
    for step in range(1, model.steps + 1):
        live = _coin_step(model, states - parked)
        ordered = sorted(live)
        pos = np.array([p for p, _ in ordered], dtype=np.int64).reshape(len(ordered), -1)
        w = np.array([d for _, d in ordered], dtype=np.int64)
        new, fate = jump(model, np.zeros(len(w), dtype=np.int64), pos, w, surface, stops)
        if leaks != "absorb" and np.any(fate == OPEN):
            i = int(np.flatnonzero(fate == OPEN)[0])
            raise open_boundary(model, pixel, [int(v) >> f for v in pos[i]], int(w[i]), step)
        moves, absorbed = {}, {}
        for i, src in enumerate(ordered):
            if fate[i] == LIVE:
                moves[src] = (tuple(int(v) for v in new[i]), src[1])
            else:
                absorbed[src] = FATES[fate[i]]
        used = live | parked | set(moves.values())
        for src in sorted(absorbed):
            if points is None:
                points = list(_parking_points(model, pixel))
            queue = free.setdefault(src[1], iter(points))
            slot = next((p for p in queue if (p, src[1]) not in used), None)
            if slot is None:
                raise InputError(f"shift: trace absorbed a walker from pixel {list(pixel.cell)} but no free "
                                 "air state is left to park it in", file=model.scene.source, field="shift")
            moves[src] = (slot, src[1])
            used.add(moves[src])
        out.append(TraceStep(frozenset(live | parked), moves, absorbed))
        parked |= {moves[src] for src in absorbed}
        states = set(moves.values()) | parked
    return tuple(out)


def state_keys(model, pos, w) -> np.ndarray:
    """One int64 per (position, direction) row, for membership tests."""
    key = np.zeros(len(w), dtype=np.int64)
    for a, size in enumerate(model.scene.size):
        key = key * (size << model.table.fraction_bits) + np.asarray(pos)[:, a]
    return key * model.table.count + np.asarray(w)


def absorbed_keys(model, pixel) -> list[np.ndarray]:
    """Per step, the state_keys of the pixel's walker states that the absorbing rule absorbs."""
    out = []
    for st in trace_walk(model, pixel):
        src = sorted(st.absorbed)
        pos = np.array([p for p, _ in src], dtype=np.int64).reshape(len(src), model.scene.dims)
        out.append(state_keys(model, pos, np.array([w for _, w in src], dtype=np.int64)))
    return out
