"""Pieces of the classical walk shared by the exact and the sampled references.

The classical walk is the one the quantum oracle encodes (docs/circuits.md), read with probabilities
instead of amplitudes: at voxel x a walker carrying direction w leaves with direction w' with
probability p(w'|w) = model.transitions[model.coin_of[x]][w', w] (identity where coin_of is -1): the
material's discretized BRDF, equal to |C[w', w]|^2 for a material with a unitary coin C.  A column may
sum to less than 1: the rest is absorption (the walk ends there and gathers nothing more).
"""

from __future__ import annotations

import numpy as np

from qrmc.errors import InputError

__all__ = ["PROBABILITY_FLOOR", "WalkLeftGridError", "transition_probabilities", "resolve_pixel",
           "initial_directions", "check_inside", "channel_index"]

# |C[w', w]|^2 at or below this is taken as exactly zero.  The Lambertian coins' block 1 - A A^H is
# zero in exact arithmetic but comes out as ~1e-16 in floating point, i.e. "probabilities" ~1e-32;
# following those phantom branches would change no value by more than d**s * 1e-24 but could make a
# valid scene look as if it left the grid.
PROBABILITY_FLOOR = 1e-24


class WalkLeftGridError(InputError, ValueError):
    """A branch of the walk with non-zero probability shifted a walker outside the voxel grid: the scene
    is bad input (exit 2), as `qrmc compile` says; still a ValueError for older callers."""


def transition_probabilities(model) -> np.ndarray:
    """(len(model.coins) + 1, d, d) array P with P[k + 1, w', w] = p_k(w'|w) and P[0] = identity.

    Index with ``model.coin_of[voxel] + 1``.  p_k is model.transitions[k] (entries >= 0, columns sum
    to <= 1).  A model without transitions falls back to |C_k|^2: entries at or below PROBABILITY_FLOOR
    are set to 0 and each column is renormalised to sum to 1 (a change of the order of 1e-32).
    """
    d = model.table.count
    mats = [np.eye(d)]
    if getattr(model, "transitions", ()):
        for p in model.transitions:
            p = np.asarray(p, float)
            if p.shape != (d, d):
                raise ValueError(f"transition matrix of shape {p.shape} does not match the {d}-direction table")
            if np.any(p < 0) or np.any(p.sum(axis=0) > 1 + 1e-9):
                raise ValueError("a transition matrix has a negative entry or a column summing to more than 1")
            mats.append(p)
        return np.stack(mats)
    for coin in model.coins:
        coin = np.asarray(coin)
        if coin.shape != (d, d):
            raise InputError(f"coin of shape {coin.shape} does not match the {d}-direction table")
        p = np.abs(coin) ** 2
        p[p <= PROBABILITY_FLOOR] = 0.0
        sums = p.sum(axis=0)
        if np.any(np.abs(sums - 1.0) > 1e-9):
            raise InputError("a coin is not unitary: the probabilities of some column do not sum to 1")
        mats.append(p / sums)
    return np.stack(mats)


def resolve_pixel(model, pixel):
    """Accept a walk.Pixel or a cell tuple; return (index in model.pixels, Pixel)."""
    cells = [p.cell for p in model.pixels]
    cell = tuple(int(c) for c in (pixel.cell if hasattr(pixel, "cell") else pixel))
    if cell not in cells:
        raise InputError(f"cell {list(cell)} is not one of the model's pixels "
                         f"(skipped: {[list(c) for c, _ in model.skipped]})")
    k = cells.index(cell)
    return k, model.pixels[k]


def initial_directions(model, pixel) -> tuple[np.ndarray, np.ndarray]:
    """(directions, probabilities) of the pixel's initial direction distribution."""
    d = model.table.count
    if pixel.kind == "air":
        return np.arange(d), np.full(d, 1.0 / d)
    if pixel.direction is None or not 0 <= pixel.direction < d:
        raise InputError(f"surface pixel {list(pixel.cell)} has no valid initial direction")
    return np.array([pixel.direction]), np.array([1.0])


def check_inside(model, voxels: np.ndarray, step: int, origin_of) -> None:
    """Raise WalkLeftGridError if any row of the (n, D) voxel array lies outside the grid.

    ``origin_of(row)`` gives the starting cell of the walker in that row, for the message.
    """
    size = np.asarray(model.scene.size)
    bad = np.any((voxels < 0) | (voxels >= size), axis=1)
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        where = voxels[row]
        raise WalkLeftGridError(
            f"scene '{model.scene.name}': a walk from pixel {list(origin_of(row))} reaches voxel "
            f"{[int(v) for v in where]} outside the grid {list(model.scene.size)} at step {step}; "
            "a valid scene keeps every walker inside (close the room with surfaces)", file=model.scene.source)


def channel_index(channel) -> int:
    """0, 1, 2 or 'r', 'g', 'b'."""
    from qrmc.files.manifest import CHANNELS

    if isinstance(channel, str):
        if channel not in CHANNELS:
            raise InputError(f"unknown channel {channel!r}; expected one of {', '.join(CHANNELS)} or 0-2")
        return CHANNELS.index(channel)
    if isinstance(channel, (bool, np.bool_)) or not isinstance(channel, (int, np.integer)) \
            or not 0 <= int(channel) < len(CHANNELS):
        raise InputError(f"expected a channel 0, 1, 2 or one of {', '.join(CHANNELS)}, got {channel!r}")
    return int(channel)
