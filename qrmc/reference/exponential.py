"""The exact classical reference: the expectation of the path value over every branch of the walk.

For a pixel with start p0 and initial direction distribution q(w0), the walk of s steps branches at
every coin: a branch is a choice of directions (w0, w1, ..., ws) with probability

    q(w0) * prod_{i=1..s} |C_{x(i-1)}[w_i, w_(i-1)]|^2,     x(i) = voxel(p0 + shift(w1) + ... + shift(wi)),

and path value f = sum_{i=1..s} Le(x_i) * prod_{k=1..i-1} Lr(x_k).  The pixel value is
emission_scale * E[f] and the quantum oracle's Pr(out = 1) is E[f] / s (qrmc/walk.py).

Rather than listing the d**s (times d for air pixels) branches one by one, this module runs the
equivalent dynamic program: it carries, for every reachable (pixel, position, direction) state, the
total over all branch prefixes ending there of probability * prod Lr (the path throughput).  Because
both the next transitions and everything f gains later depend only on (position, direction), summing
the prefixes that meet in one state is just distributing a product over a sum: the result is the same
sum over all branches, term for term, up to floating-point reassociation (tests check it against a
plain enumeration to 1e-12).  The work per step is bounded by (reachable states) * d instead of d**s.

Transitions with |C|^2 <= PROBABILITY_FLOOR (1e-24; floating-point residue of zero entries) are
dropped.  A branch of non-zero probability that leaves the grid raises WalkLeftGridError (a
ValueError), whatever its throughput, except where `shift: trace`'s absorbing rule ends it
(exponential_expectations).
"""

from __future__ import annotations

import numpy as np

from qrmc.compile.walk.shifts import advance, surface_mask, trace_stops
from qrmc.compile.walk.trace_walk import LIVE, OPEN, jump
from .transitions import (PROBABILITY_FLOOR, channel_index, check_inside, initial_directions, resolve_pixel,
                    transition_probabilities)

__all__ = ["exponential_lightmap", "exponential_pixel", "exponential_probability",
           "exponential_expectations"]

_KEY_LIMIT = 1 << 62


def _merge(model, pid, pos, w, wt):
    """Sum the weights of rows with equal (pixel, position, direction)."""
    f = model.table.fraction_bits
    d = model.table.count
    extents = [s << f for s in model.scene.size]
    npix = int(pid.max()) + 1 if len(pid) else 1
    span = npix * d
    for e in extents:
        span *= e
    if span < _KEY_LIMIT:
        key = pid.astype(np.int64)
        for a, e in enumerate(extents):
            key = key * e + pos[:, a]
        key = key * d + w
        _, first, inv = np.unique(key, return_index=True, return_inverse=True)
    else:  # too many states for one int64 key: compare the columns
        cols = np.column_stack([pid, pos, w])
        _, first, inv = np.unique(cols, axis=0, return_index=True, return_inverse=True)
    inv = inv.reshape(-1)
    merged = np.empty((len(first), wt.shape[1]))
    for c in range(wt.shape[1]):
        merged[:, c] = np.bincount(inv, weights=wt[:, c], minlength=len(first))
    return pid[first], pos[first], w[first], merged


def exponential_expectations(model, pixels=None, leaks: str = "refuse") -> np.ndarray:
    """E[f] for each pixel (default: model.pixels, in order) and channel: shape (len(pixels), 3).

    These are in the scene's normalised units (model.le is emission / emission_scale); multiply by
    model.emission_scale for pixel values, divide by model.steps for the oracle's Pr(out = 1).
    With `shift: trace` a branch ends where the absorbing rule absorbs its walker (leaves through a
    wall, enters an interior voxel, or lands on a state a nearer walker of the same pixel lands on:
    walk/trace_walk.py), as the circuit's parked walkers do; an open boundary raises.
    `leaks="absorb"` (exploration only, benchmarks/physical_gap.py; no circuit compiles it) also ends a
    branch that crosses an open boundary, and with `shift: march` one that leaves the grid or enters an
    interior voxel, as if the world outside were black; `"refuse"` (every qrmc command) raises there.
    """
    if leaks not in ("refuse", "absorb"):
        raise ValueError(f"leaks must be 'refuse' or 'absorb', got {leaks!r}")
    pixels = tuple(model.pixels) if pixels is None else tuple(pixels)
    table = model.table
    f = table.fraction_bits
    dims = model.scene.dims
    s = model.steps
    probs = transition_probabilities(model)
    surface = surface_mask(model)
    stops = trace_stops(model) if model.scene.shift == "trace" else None
    coin_of, le, lr = model.coin_of, model.le, model.lr
    nch = le.shape[-1]
    npix = len(pixels)
    acc = np.zeros((npix, nch))
    if npix == 0:
        return acc

    pid_l, pos_l, w_l, q_l = [], [], [], []
    for k, px in enumerate(pixels):
        dirs, q = initial_directions(model, px)
        start = np.asarray(model.start_position(px.cell), dtype=np.int64)
        pid_l.append(np.full(len(dirs), k, dtype=np.int64))
        pos_l.append(np.broadcast_to(start, (len(dirs), dims)))
        w_l.append(dirs.astype(np.int64))
        q_l.append(q)
    pid = np.concatenate(pid_l)
    pos = np.concatenate(pos_l).astype(np.int64)
    w = np.concatenate(w_l)
    wt = np.repeat(np.concatenate(q_l)[:, None], nch, axis=1)
    check_inside(model, pos >> f, 0, lambda r: pixels[pid[r]].cell)

    for i in range(1, s + 1):
        vox = pos >> f
        cid = coin_of[tuple(vox.T)] + 1
        trans = probs[cid, :, w]  # (n, d): probability of each outgoing direction
        # trace: the support trace_walk decides collisions on (p > 1e-24), which the circuit has too
        src, w = np.nonzero(trans > PROBABILITY_FLOOR if stops is not None else trans)
        wt = wt[src] * trans[src, w][:, None]
        if model.scene.shift == "trace" or leaks == "absorb":
            pos, fate = jump(model, pid[src], pos[src], w, surface, stops)
            pid = pid[src]
            # trace absorbs by its rule (walk/trace_walk.py); an open boundary raises below unless absorbed
            keep = (fate == LIVE) | ((fate == OPEN) & (leaks != "absorb"))
            pid, pos, w, wt = pid[keep], pos[keep], w[keep], wt[keep]
        else:
            pos = advance(model, pos[src], w, surface)
            pid = pid[src]
        vox = pos >> f
        check_inside(model, vox, i, lambda r: pixels[pid[r]].cell)
        at = tuple(vox.T)
        gain = wt * le[at]
        for c in range(nch):
            acc[:, c] += np.bincount(pid, weights=gain[:, c], minlength=npix)
        if i < s:
            wt = wt * lr[at]
            pid, pos, w, wt = _merge(model, pid, pos, w, wt)
    return acc


def exponential_lightmap(model, leaks: str = "refuse") -> np.ndarray:
    """Exact pixel values, shape scene.size + (3,): emission_scale * E[f] per cell and RGB channel.

    Cells that are not pixels of the model (model.skipped interior voxels, or cells outside an
    explicit 'cells' list) are NaN.  `leaks`: as in exponential_expectations.
    """
    out = np.full(tuple(model.scene.size) + (model.le.shape[-1],), np.nan)
    values = exponential_expectations(model, leaks=leaks) * model.emission_scale
    for px, v in zip(model.pixels, values):
        out[px.cell] = v
    return out


def exponential_pixel(model, pixel, channel) -> float:
    """Exact value of one pixel (a walk.Pixel or its cell) in one channel (0-2 or 'r', 'g', 'b')."""
    _, px = resolve_pixel(model, pixel)
    c = channel_index(channel)
    return float(exponential_expectations(model, (px,))[0, c] * model.emission_scale)


def exponential_probability(model, pixel, channel) -> float:
    """The quantum oracle's Pr(out = 1) for this pixel and channel under the classical walk: E[f] / s."""
    _, px = resolve_pixel(model, pixel)
    c = channel_index(channel)
    return float(exponential_expectations(model, (px,))[0, c] / model.steps)
