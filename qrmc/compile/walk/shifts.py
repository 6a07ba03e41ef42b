"""Where one walk step takes a walker (positions in register units, 2**-fraction_bits voxels).

`march` (the thesis' ray marcher) adds the direction's table displacement once.  `trace` (thesis §7.5,
one step per bounce) keeps adding it until the walker stands in a surface voxel (the leak rule below
says which): the march with the air steps collapsed.

The leak rule.  A traced walker stops at the first lattice point in a surface voxel that it reaches from
air (the previous lattice point of its march lies in air), whatever the voxel's normal: a ray from the
room hits what it meets.  A walker still inside the surface it is leaving (the previous point lies in a
surface voxel) passes through surface voxels whose (snapped) normal n points along w, u_w . n > 0 (w is
one of their outgoing directions): the voxel it is leaving, and the neighbouring wall voxel a grazing
direction of a fine table clips; it stops in one that faces it or meets it edge-on, and in interior
voxels (no normal; the validator refuses the scene).  Without the rule such a walker "lands" inside
the wall, where the coin turns part of it into the wall and out of the grid; with it, the walker
reaches the surface across the room, as the physical ray from the surface would.  On the shipped
compass8 scenes no walker meets a surface from behind, so nothing changes there.

Injectivity.  For one direction the stopping set is fixed, so two walkers whose traces end at the same
point lie on one lattice line through it and the farther one passes the nearer's start.  They collide
only if that start is not a stop for w, i.e. the farther walker stood behind the nearer one inside the
same stretch of back-facing surface; walk/trace_walk.py's absorbing rule then keeps the nearer one (no
shipped scene with its own table has such a pair; tiny2d with circle:24 does).  Sub-voxel positions
are kept as in `march`: dropping them would make two walkers of a fine table land on one state.
"""

from __future__ import annotations

import numpy as np

__all__ = ["advance", "surface_mask", "trace_stops", "surface_or_air_pass"]


def surface_mask(model) -> np.ndarray:
    kinds = np.array([m.is_surface for m in model.scene.materials])
    return kinds[model.scene.grid]


def trace_stops(model) -> np.ndarray:
    """grid + (d,) booleans: where a traced walker moving along w that is still inside a surface stops:
    every surface voxel but those whose normal points along w (module docstring)."""
    from .materials import DOT_TOL

    surface = surface_mask(model)
    unit = model.table.unit
    stops = np.repeat(surface[..., None], model.table.count, axis=-1)
    for cell, n in model.normals.items():
        stops[cell] = unit @ unit[n] <= DOT_TOL
    return stops


def surface_or_air_pass(is_surface, came_from_air, stop_here):
    """Whether a traced walker moves on from a lattice point: through air, and through a surface voxel
    it entered from another surface voxel when that voxel faces away from it."""
    return ~is_surface | (~came_from_air & ~stop_here)


def advance(model, pos: np.ndarray, w: np.ndarray, surface: np.ndarray | None = None,
            stops: np.ndarray | None = None, crossed: bool = False):
    """New positions (n, D) after one step along directions w (n,); a walker that leaves the grid keeps
    the first position outside it, so callers can report it.  `surface` (surface_mask) and `stops`
    (trace_stops) may be passed by callers that step many times.  crossed=True also returns, per
    walker, whether it stood in air on the way (its start included): a traced walker that leaves the
    grid without crossing air left through the wall it stood in (walk/trace_walk.py)."""
    shifts = np.asarray(model.table.shifts, dtype=np.int64)
    pos = np.asarray(pos, dtype=np.int64)
    new = pos + shifts[w]
    f = model.table.fraction_bits
    surface = surface_mask(model) if surface is None else surface
    if model.scene.shift == "march":
        return (new, ~surface[tuple((pos >> f).T)]) if crossed else new
    extent = np.array(model.scene.size, dtype=np.int64) << f
    stops = trace_stops(model) if stops is None else stops
    w = np.asarray(w, dtype=np.int64)
    in_air = ~surface[tuple((pos >> f).T)]
    for _ in range(int(extent.max()) * 2 + 2):
        inside = np.all((new >= 0) & (new < extent), axis=1)
        active = np.zeros(len(new), dtype=bool)
        at = tuple((new[inside] >> f).T)
        came_from_air = ~surface[tuple(((new[inside] - shifts[w[inside]]) >> f).T)]
        in_air[inside] |= ~surface[at]
        active[inside] = surface_or_air_pass(surface[at], came_from_air, stops[at + (w[inside],)])
        if not active.any():
            return (new, in_air) if crossed else new
        new[active] += shifts[w[active]]
    raise AssertionError("a traced walker neither hit a surface nor left the grid")
