"""Binomial likelihood of the recorded circuits as a function of t = 2θ/π."""
from __future__ import annotations

import math
from collections import defaultdict

import numpy as np
from scipy.special import xlogy

from .angles import HALF_PI, folded_phase

__all__ = ["pooled", "log_likelihood", "fisher_sigma", "maximize_likelihood", "likelihood_region", "MAX_GRID"]

MAX_GRID = 2_000_000


def pooled(records) -> list[tuple[int, int, int]]:
    """(n = 2k+1, shots, ones) with equal k merged: same likelihood, less work."""
    totals: dict[int, list[int]] = defaultdict(lambda: [0, 0])
    for record in records:
        if len(record) != 3:
            raise ValueError(f"{tuple(record)!r} is not a (k, shots, ones) record of Q^k A: the likelihood here "
                             "has no diluted circuits (GridPosterior has)")
        k, shots, ones = record
        totals[2 * k + 1][0] += shots
        totals[2 * k + 1][1] += ones
    return [(n, m, h) for n, (m, h) in sorted(totals.items())]


def log_likelihood(t, records) -> np.ndarray:
    return _LogLikelihood(records)(t)


class _LogLikelihood:
    """log L(t) with the records pooled once into arrays; vectorised over t."""

    CHUNK = 1 << 20  # grid points x levels per block, bounding memory on huge grids

    def __init__(self, records):
        self.n, self.m, self.h = (np.array(col, dtype=float) for col in zip(*pooled(records)))

    def __call__(self, t) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.empty(t.size)
        step = max(1, self.CHUNK // self.n.size)
        with np.errstate(divide="ignore", invalid="ignore"):
            for start in range(0, t.size, step):
                f = folded_phase(self.n, t[start:start + step, None])
                # p = sin²(πf/2), 1 - p = sin²(π(1-f)/2): both exact zeros at the branch
                # ends, and xlogy keeps 0·log 0 = 0 there.
                terms = xlogy(self.h, np.sin(HALF_PI * f)) + xlogy(self.m - self.h, np.sin(HALF_PI * (1 - f)))
                out[start:start + step] = 2 * terms.sum(axis=1)
        return out


def fisher_sigma(records) -> float:
    """1/sqrt(Fisher information) in t; per shot it is π²n², independent of t."""
    info = sum(m * n * n for n, m, _ in pooled(records))
    return 1.0 / (math.pi * math.sqrt(info))


def _grid(records, low: float, high: float):
    """Grid one Fisher width apart: it samples every peak of the (aliased, multimodal)
    likelihood; the end points are kept so boundary maxima (a = 0, a = 1) are exact."""
    spacing = fisher_sigma(records)
    count = int(min(max(math.ceil((high - low) / spacing), 64), MAX_GRID)) + 1
    grid = np.linspace(low, high, count)
    return grid, _LogLikelihood(records)(grid)


def _polish(grid, values, records, candidates: int = 3) -> tuple[float, float]:
    """Refine the best few local maxima of the grid with bounded Brent.

    With one grid point per Fisher width the log-likelihood changes by about 1/2
    between points, so a peak more than 2 below the best grid value cannot overtake it.
    """
    loglik = _LogLikelihood(records)
    padded = np.concatenate(([-np.inf], values, [-np.inf]))
    is_peak = (padded[1:-1] >= padded[:-2]) & (padded[1:-1] >= padded[2:])
    peaks = np.flatnonzero(is_peak)
    peaks = peaks[np.argsort(values[peaks])[::-1][:candidates]]
    # Peaks far below the best cannot win by moving less than a grid step.
    peaks = peaks[values[peaks] >= values[peaks[0]] - 2.0]
    best_t, best_value = float(grid[peaks[0]]), float(values[peaks[0]])
    for i in peaks:
        lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
        if hi <= lo:
            continue
        from scipy.optimize import minimize_scalar  # here: scipy.optimize takes ~0.5 s to import
        res = minimize_scalar(lambda x: -loglik(x)[0], bounds=(lo, hi),
                              method="bounded", options={"xatol": (hi - lo) * 1e-6})
        if res.success and -res.fun > best_value:
            best_t, best_value = float(res.x), -float(res.fun)
    return best_t, best_value


def maximize_likelihood(records, low: float = 0.0, high: float = 1.0) -> float:
    """Global maximiser of the likelihood on [low, high]."""
    if high <= low:
        return low
    grid, values = _grid(records, low, high)
    return _polish(grid, values, records)[0]


def likelihood_region(records, low: float, high: float, drop: float) -> tuple[float, float, float]:
    """(t_hat, lo, hi): the maximiser and the hull of {log L >= max − drop} in [low, high].

    With drop = z²/2 this is the likelihood-ratio interval (Wilks).  Several peaks
    within `drop` give a wide hull — the honest answer when the data are ambiguous.
    """
    if high <= low:
        return low, low, low
    grid, values = _grid(records, low, high)
    t_hat, best = _polish(grid, values, records)
    inside = np.flatnonzero(values >= best - drop)
    if inside.size == 0:
        return t_hat, t_hat, t_hat
    level = best - drop
    loglik = _LogLikelihood(records)

    def edge(i_in: int, i_out: int) -> float:
        # The level set ends between an inside and an outside grid point: find it.
        if not 0 <= i_out < grid.size:
            return float(grid[i_in])
        from scipy.optimize import brentq
        return float(brentq(lambda x: loglik(x)[0] - level,
                            grid[i_out], grid[i_in], xtol=abs(grid[1] - grid[0]) * 1e-6))

    lo, hi = edge(inside[0], inside[0] - 1), edge(inside[-1], inside[-1] + 1)
    return t_hat, min(lo, t_hat), max(hi, t_hat)
