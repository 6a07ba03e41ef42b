"""Where one walk step takes a walker (positions in register units, 2**-fraction_bits voxels).

`march` (the thesis' ray marcher) adds the direction's table displacement once.  `trace` (thesis §7.5,
one step per bounce) keeps adding it until the walker stands in a surface voxel: the march with the air
steps collapsed.  Restricted to one direction, `trace` is injective on any set of positions: two walkers
whose marches end at the same point lie on one lattice line through it, and the nearer one stands on the
farther one's march, which would have stopped there.  So it is a partial permutation, which the circuit
completes (compile/circuit/trace_shift.py).  Sub-voxel positions are kept as in `march`: dropping them
would make two walkers of a fine table land on one state.
"""

from __future__ import annotations

import numpy as np

__all__ = ["advance", "surface_mask"]


def surface_mask(model) -> np.ndarray:
    kinds = np.array([m.is_surface for m in model.scene.materials])
    return kinds[model.scene.grid]


def advance(model, pos: np.ndarray, w: np.ndarray, surface: np.ndarray | None = None) -> np.ndarray:
    """New positions (n, D) after one step along directions w (n,); a walker that leaves the grid keeps
    the first position outside it, so callers can report it."""
    shifts = np.asarray(model.table.shifts, dtype=np.int64)
    new = np.asarray(pos, dtype=np.int64) + shifts[w]
    if model.scene.shift == "march":
        return new
    f = model.table.fraction_bits
    extent = np.array(model.scene.size, dtype=np.int64) << f
    surface = surface_mask(model) if surface is None else surface
    for _ in range(int(extent.max()) * 2 + 2):
        inside = np.all((new >= 0) & (new < extent), axis=1)
        active = np.zeros(len(new), dtype=bool)
        active[inside] = ~surface[tuple((new[inside] >> f).T)]
        if not active.any():
            return new
        new[active] += shifts[w[active]]
    raise AssertionError("a traced walker neither hit a surface nor left the grid")
