"""The sampled classical reference: N random walks per pixel and channel, the classical ray marcher.

Each path follows the walk of qrmc/walk.py with probabilities |C[w', w]|^2 (see exponential.py); its
value is f = sum_i Le(x_i) prod_{k<i} Lr(x_k), and the estimate of a pixel is
emission_scale * mean(f) with standard error emission_scale * std(f, ddof=1) / sqrt(N).

Random streams: the integer seed becomes ``root = numpy.random.SeedSequence(seed)``; pixel k of
model.pixels (its index there, sorted as build_walk sorts them) and channel c draw from
``SeedSequence(root.entropy, spawn_key=(k, c))``, which is exactly ``root.spawn(K)[k].spawn(3)[c]``.
So every pixel and channel has its own independent stream, and a pixel's estimate does not depend on
which other pixels are computed or in what order.  Within a stream, paths are drawn in blocks of
CHUNK: per block, one array of initial directions (air pixels), then per step one array of uniforms.
"""

from __future__ import annotations

import math

import numpy as np

from qrmc.compile.walk.shifts import advance, surface_mask
from qrmc.compile.walk.trace_walk import absorbed_keys, state_keys
from .transitions import (channel_index, check_inside, initial_directions, resolve_pixel,
                    transition_probabilities)
from qrmc.errors import InputError

__all__ = ["montecarlo_lightmap", "montecarlo_pixel", "montecarlo_paths", "pixel_stream", "CHUNK"]

CHUNK = 1 << 16


def _root(seed) -> np.random.SeedSequence:
    if isinstance(seed, np.random.SeedSequence):
        return seed
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"expected a non-negative integer seed (or a numpy SeedSequence), got {seed!r}; "
                         "the reference is reproducible only with an explicit seed")
    return np.random.SeedSequence(int(seed))


def pixel_stream(seed, pixel_index: int, channel: int) -> np.random.Generator:
    """The generator of pixel `pixel_index` (its index in model.pixels) and channel 0-2."""
    root = _root(seed)
    key = tuple(root.spawn_key) + (int(pixel_index), int(channel))
    return np.random.Generator(np.random.PCG64(
        np.random.SeedSequence(root.entropy, spawn_key=key, pool_size=root.pool_size)))


def _check_samples(samples) -> int:
    if isinstance(samples, (bool, np.bool_)) or not isinstance(samples, (int, np.integer)) or samples < 1:
        raise InputError(f"expected a positive whole number of samples per pixel, got {samples!r}")
    return int(samples)


def _walk_paths(model, pixel, channel: int, n: int, rng: np.random.Generator, cum, shifts) -> np.ndarray:
    """Values f of n independent paths from `pixel` in `channel`."""
    table = model.table
    f = table.fraction_bits
    dims = model.scene.dims
    le = model.le[..., channel]
    lr = model.lr[..., channel]
    dirs, _ = initial_directions(model, pixel)  # air: uniform, surface: one direction
    if len(dirs) == 1:
        w = np.full(n, dirs[0], dtype=np.int64)
    else:  # air pixels: uniform over the table
        w = rng.integers(0, len(dirs), size=n)
    pos = np.broadcast_to(np.asarray(model.start_position(pixel.cell), np.int64), (n, dims)).copy()
    value = np.zeros(n)
    through = np.ones(n)
    alive = np.ones(n, dtype=bool)
    origin = lambda r: pixel.cell  # noqa: E731
    surface = surface_mask(model)
    absorbed = absorbed_keys(model, pixel) if model.scene.shift == "trace" else None
    for i in range(1, model.steps + 1):
        vox = pos >> f
        cid = model.coin_of[tuple(vox.T)] + 1
        rows = cum[cid, :, w]  # (n, d) cumulative probabilities over outgoing directions
        u = rng.random(n)  # in [0, 1)
        # first index whose cumulative probability exceeds u: never a zero-probability direction
        # (its cumulative value equals its predecessor's), and one always exists (the last is 1.0)
        w = np.argmax(rows > u[:, None], axis=1)
        alive &= u < rows[:, -1]  # past a sub-stochastic column's total: absorbed, the walk ends here
        if absorbed is not None:  # trace's absorbing rule (walk/trace_walk.py), decided on the support
            alive &= ~np.isin(state_keys(model, pos, w), absorbed[i - 1])
        through[~alive] = 0.0
        pos = np.where(alive[:, None], advance(model, pos, w, surface), pos)
        vox = pos >> f
        check_inside(model, vox, i, origin)
        at = tuple(vox.T)
        value += through * le[at]
        if i < model.steps:
            through *= lr[at]
    return value


def _chunks(model, k: int, pixel, channel: int, samples: int, seed, cum, shifts):
    """Path values f (normalised units) of pixel k's stream, in blocks of at most CHUNK."""
    rng = pixel_stream(seed, k, channel)
    done = 0
    while done < samples:
        n = min(CHUNK, samples - done)
        yield _walk_paths(model, pixel, channel, n, rng, cum, shifts)
        done += n


def _estimate(model, k: int, pixel, channel: int, samples: int, seed, cum, shifts):
    total = 0.0
    total_sq = 0.0
    for v in _chunks(model, k, pixel, channel, samples, seed, cum, shifts):
        total += float(v.sum())
        total_sq += float(v @ v)
    mean = total / samples
    if samples > 1:
        var = max(0.0, (total_sq - samples * mean * mean) / (samples - 1))
        err = math.sqrt(var / samples)
    else:
        err = math.nan
    scale = model.emission_scale
    return mean * scale, err * scale


def _tables(model):
    probs = transition_probabilities(model)
    cum = np.cumsum(probs, axis=1)  # along w' for each (coin, ., w)
    # x / x is exactly 1.0, so the last positive-probability direction and any zero-probability ones
    # after it get exactly 1.0
    total = cum[:, -1:, :]
    cum = np.where(np.abs(total - 1.0) <= 1e-9, cum / np.where(total > 0, total, 1.0), cum)
    return cum, np.asarray(model.table.shifts, dtype=np.int64)


def montecarlo_pixel(model, pixel, channel, samples_per_pixel: int, seed) -> tuple[float, float]:
    """(estimate, standard error) of one pixel (a walk.Pixel or its cell) and channel.

    Uses the same stream as montecarlo_lightmap with the same seed, so it returns the same numbers as
    that pixel's entry there.  The standard error is NaN for a single sample.
    """
    k, px = resolve_pixel(model, pixel)
    c = channel_index(channel)
    n = _check_samples(samples_per_pixel)
    cum, shifts = _tables(model)
    return _estimate(model, k, px, c, n, _root(seed), cum, shifts)


def montecarlo_lightmap(model, samples_per_pixel: int, seed) -> tuple[np.ndarray, np.ndarray]:
    """(values, stderr), each of shape scene.size + (3,); cells that are not pixels are NaN."""
    n = _check_samples(samples_per_pixel)
    root = _root(seed)
    cum, shifts = _tables(model)
    shape = tuple(model.scene.size) + (model.le.shape[-1],)
    values = np.full(shape, np.nan)
    errors = np.full(shape, np.nan)
    for k, px in enumerate(model.pixels):
        for c in range(shape[-1]):
            values[px.cell + (c,)], errors[px.cell + (c,)] = _estimate(model, k, px, c, n, root, cum,
                                                                       shifts)
    return values, errors


def montecarlo_paths(model, pixel, channel, samples_per_pixel: int, seed) -> np.ndarray:
    """The individual path values emission_scale * f behind montecarlo_pixel (same stream, same order):
    their mean is its estimate."""
    k, px = resolve_pixel(model, pixel)
    c = channel_index(channel)
    n = _check_samples(samples_per_pixel)
    cum, shifts = _tables(model)
    parts = list(_chunks(model, k, px, c, n, _root(seed), cum, shifts))
    return np.concatenate(parts) * model.emission_scale
