"""Pieces of the classical walk shared by the exact and the sampled references.

The classical walk is the one the quantum oracle encodes (qrmc/walk.py, docs/circuits.md), read with
probabilities instead of amplitudes: at voxel x a walker carrying direction w leaves with direction w'
with probability |C[w', w]|^2, C = model.coins[model.coin_of[x]] (identity where coin_of is -1).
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
    """(len(model.coins) + 1, d, d) array P with P[k + 1, w', w] = |C_k[w', w]|^2 and P[0] = identity.

    Index with ``model.coin_of[voxel] + 1``.  Entries at or below PROBABILITY_FLOOR are set to 0;
    each column is then renormalised to sum to 1 (a change of the order of 1e-32).
    """
    d = model.table.count
    mats = [np.eye(d)]
    for coin in model.coins:
        coin = np.asarray(coin)
        if coin.shape != (d, d):
            raise ValueError(f"coin of shape {coin.shape} does not match the {d}-direction table")
        p = np.abs(coin) ** 2
        p[p <= PROBABILITY_FLOOR] = 0.0
        sums = p.sum(axis=0)
        if np.any(np.abs(sums - 1.0) > 1e-9):
            raise ValueError("a coin is not unitary: the probabilities of some column do not sum to 1")
        mats.append(p / sums)
    return np.stack(mats)


def resolve_pixel(model, pixel):
    """Accept a walk.Pixel or a cell tuple; return (index in model.pixels, Pixel)."""
    cells = [p.cell for p in model.pixels]
    cell = tuple(int(c) for c in (pixel.cell if hasattr(pixel, "cell") else pixel))
    if cell not in cells:
        raise ValueError(f"cell {list(cell)} is not one of the model's pixels "
                         f"(skipped: {[list(c) for c, _ in model.skipped]})")
    k = cells.index(cell)
    return k, model.pixels[k]


def initial_directions(model, pixel) -> tuple[np.ndarray, np.ndarray]:
    """(directions, probabilities) of the pixel's initial direction distribution."""
    d = model.table.count
    if pixel.kind == "air":
        return np.arange(d), np.full(d, 1.0 / d)
    if pixel.direction is None or not 0 <= pixel.direction < d:
        raise ValueError(f"surface pixel {list(pixel.cell)} has no valid initial direction")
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
            raise ValueError(f"unknown channel {channel!r}; expected one of {', '.join(CHANNELS)} or 0-2")
        return CHANNELS.index(channel)
    if isinstance(channel, (bool, np.bool_)) or not isinstance(channel, (int, np.integer)) \
            or not 0 <= int(channel) < len(CHANNELS):
        raise ValueError(f"expected a channel 0, 1, 2 or one of {', '.join(CHANNELS)}, got {channel!r}")
    return int(channel)
