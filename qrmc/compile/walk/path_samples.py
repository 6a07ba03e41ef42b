"""The emulated evaluation's classical ray marcher (thesis §5.2): P sampled walks per camera hit.

The walk is the one the quantum oracle encodes (docs/circuits.md), read with probabilities: at voxel x a
walker carrying w leaves with w' with probability |C_x[w', w]|^2, then shifts by the table's rounded
displacement.  Each hit k of model.pixels draws from its own stream SeedSequence(seed, spawn_key=(k,)),
so a hit's paths do not depend on the other hits.  The same paths serve all three channels.
"""

from __future__ import annotations

import numpy as np

from qrmc.errors import InputError
from .shifts import advance, surface_mask
from .trace_walk import absorbed_keys, grave_voxel, state_keys

__all__ = ["sample_paths", "path_values", "DEFAULT_PATHS", "PATH_SEED"]

DEFAULT_PATHS = 32  # the thesis' figure (Figs 5.2, 5.3)
PATH_SEED = 0


def _cumulative(model) -> tuple[np.ndarray, np.ndarray]:
    """(cumulative p(w'|w) normalised per column, each column's total) per coin index + 1 (0: identity).
    p is the model's scattering matrices (a material without a unitary coin has only those), else |C|^2."""
    d = model.table.count
    trans = model.transitions or tuple(np.abs(np.asarray(c)) ** 2 for c in model.coins)
    p = np.stack([np.eye(d)] + [np.asarray(m, float)[:d, :d] for m in trans])
    p[p <= 1e-24] = 0.0  # floating-point residue of exact zeros (see reference/transitions.py)
    cum = np.cumsum(p, axis=1)
    total = cum[:, -1, :]
    return cum / np.where(total > 0, total, 1.0)[:, None, :], total


def sample_paths(model, index: int, paths: int, seed: int = PATH_SEED) -> np.ndarray:
    """(paths, steps, dims) voxels x_1..x_s of `paths` walks from model.pixels[index]; each step is the
    scene's shift (march, or trace to the next surface: walk/shifts.py).  A path that trace's absorbing
    rule absorbs (walk/trace_walk.py) stands in an emission-free air voxel from then on."""
    pixel = model.pixels[index]
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(index,))))
    f = model.table.fraction_bits
    cum, total = _cumulative(model)
    surface = surface_mask(model)
    pos = np.tile(np.asarray(model.start_position(pixel.cell), np.int64), (paths, 1))
    w = np.full(paths, pixel.direction, np.int64)
    out = np.empty((paths, model.steps, model.scene.dims), np.int64)
    size = np.asarray(model.scene.size)
    absorbed = absorbed_keys(model, pixel) if model.scene.shift == "trace" else None
    dead = np.zeros(paths, dtype=bool)
    grave = None
    for i in range(model.steps):
        vox = pos >> f
        cid = model.coin_of[tuple(vox.T)] + 1
        lossy = np.abs(total[cid, w] - 1.0) > 1e-9
        if np.any(lossy):  # an absorbing scattering matrix: the sampled paths would need to die
            cell = tuple(int(c) for c in vox[np.flatnonzero(lossy)[0]])
            raise InputError(f"the emulated evaluation samples walks by their scattering probabilities, but "
                             f"'{model.scene.material_at(cell).name}' at voxel {list(cell)} absorbs part of "
                             "them (p(w'|w) sums below 1); use --evaluation quantum", field="--evaluation")
        u = rng.random(paths)
        w = np.argmax(cum[cid, :, w] > u[:, None], axis=1)
        if absorbed is not None:  # trace's absorbing rule: from here on the path stands in Le = 0 air
            dead |= np.isin(state_keys(model, pos, w), absorbed[i])
        pos = np.where(dead[:, None], pos, advance(model, pos, w, surface))
        if dead.any() and grave is None:
            grave = np.asarray(grave_voxel(model, pixel))  # found once: it scans the whole grid
        vox = np.where(dead[:, None], grave if grave is not None else 0, pos >> f)
        if np.any((vox < 0) | (vox >= size)):
            raise ValueError(f"a sampled walk from {list(pixel.cell)} left the grid")  # check_walks forbids it
        out[:, i] = vox
    return out


def path_values(model, voxels: np.ndarray, channel: int) -> np.ndarray:
    """f_p = sum_i Le(x_i) prod_{k<i} Lr(x_k) per path, in normalised units (le / emission_scale)."""
    le = model.le[..., channel][tuple(np.moveaxis(voxels, -1, 0))]  # (P, s)
    lr = model.lr[..., channel][tuple(np.moveaxis(voxels, -1, 0))]
    through = np.cumprod(np.concatenate([np.ones((len(voxels), 1)), lr[:, :-1]], axis=1), axis=1)
    return (le * through).sum(axis=1)
