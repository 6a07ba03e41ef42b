"""Posterior of t = 2θ/π on an adaptive grid, from binomial records of Q^k A.

The prior is uniform in θ.  The grid covers only the support where the log posterior is
within `DROP` of its maximum (padded), and is rebuilt from all records whenever that
region shrinks to a quarter of the grid (one window per cluster of plausible t), so the
grid spacing stays a small fraction of the posterior width however narrow it gets.  Mass outside the support is below
e^-DROP relative to the peak: dropping it changes any interval by far less than its
confidence level.
"""
from __future__ import annotations

import math
from collections import defaultdict

import numpy as np
from scipy.special import gammaln, xlog1py, xlogy

from .angles import HALF_PI, amplitude_from_angle, angle_from_amplitude, circuit_probability, diluted_angle, folded_phase

__all__ = ["GridPosterior", "SMALL_BUDGET", "small_budget_level", "small_budget_note", "DROP", "POINTS", "PER_BRANCH",
           "MAX_POINTS", "MODE_NOTE_MASS", "mode_note", "posterior_estimate"]

DROP = 20.0       # log-posterior drop that bounds the support (mass e^-20 per point)
POINTS = 1024     # grid points over the support
PER_BRANCH = 24   # fewest grid points per monotone branch of any circuit used
MAX_POINTS = 1 << 20


def _loglik(n, m, h, t):
    """Σ over pooled circuits (n, m shots, h ones) of the binomial log likelihood at t (a 1-D grid,
    or one row of angles per circuit: a diluted circuit's t_s)."""
    t = np.asarray(t, dtype=float)
    f = folded_phase(np.asarray(n, dtype=float)[:, None], t[None, :] if t.ndim == 1 else t)
    with np.errstate(divide="ignore"):
        # p = sin²(πf/2), 1 − p = sin²(π(1 − f)/2): exact zeros at the branch ends.
        lp = 2 * np.log(np.sin(HALF_PI * f))
        lq = 2 * np.log(np.sin(HALF_PI * (1 - f)))
    h = np.asarray(h, dtype=float)[:, None]
    miss = np.asarray(m, dtype=float)[:, None] - h
    # 0·log 0 = 0: a count of zero contributes nothing, even where p is exactly 0.
    with np.errstate(invalid="ignore"):
        terms = np.where(h > 0, h * lp, 0.0) + np.where(miss > 0, miss * lq, 0.0)
    return terms.sum(axis=0)


class GridPosterior:
    """Posterior over t ∈ [0, 1] given the circuits added so far.

    The grid is a union of windows (one per cluster of plausible t, e.g. aliases the
    data cannot yet exclude), each uniformly spaced; every point carries its cell width
    so masses stay right on the non-uniform grid.
    """

    def __init__(self, points: int = POINTS, low: float = 0.0, high: float = 1.0):
        if not 0.0 <= low < high <= 1.0:
            raise ValueError(f"need 0 <= low < high <= 1, got {low}, {high}")
        self.points = int(points)
        self.counts: dict[int, list[int]] = defaultdict(lambda: [0, 0])
        # Circuits of diluted oracles, (n, scale, good) -> [shots, ones] (`grover.diluted_oracle`).
        self.diluted: dict[tuple[int, float, int], list[int]] = defaultdict(lambda: [0, 0])
        self._build([(float(low), float(high))])

    @classmethod
    def from_records(cls, records, low: float = 0.0, high: float = 1.0, points: int = POINTS):
        """Posterior restricted to [low, high] (a window known to hold t) given records."""
        post = cls(points, low, high)
        for record in records:
            post.add(*record)
        return post

    # -- grid -------------------------------------------------------------------------
    def _build(self, windows, points: int | None = None) -> None:
        total = sum(hi - lo for lo, hi in windows)
        ts, cells = [], []
        for lo, hi in windows:
            count = max(32, int(round((points or self.points) * (hi - lo) / total)))
            ts.append(np.linspace(lo, hi, count))
            cells.append(np.full(count, (hi - lo) / (count - 1)))
        self.windows = list(windows)
        self.t = np.concatenate(ts)
        self.cell = np.concatenate(cells)
        self.a = amplitude_from_angle(self.t)
        if self.counts:
            ns = np.array(list(self.counts), dtype=float)
            ms = np.array([c[0] for c in self.counts.values()], dtype=float)
            hs = np.array([c[1] for c in self.counts.values()], dtype=float)
            self.log = _loglik(ns, ms, hs, self.t)
        else:
            self.log = np.zeros(self.t.size)
        for (n, scale, good), (m, h) in self.diluted.items():
            self.log = self.log + _loglik([n], [m], [h], diluted_angle(self.t, scale, good)[None, :])
        self._normalise()

    def _normalise(self) -> None:
        top = self.log.max()
        if not math.isfinite(top):  # cannot happen for data the model can produce
            raise ValueError("records have zero likelihood everywhere")
        self.w = np.exp(self.log - top) * self.cell
        self.w /= self.w.sum()

    def finest_n(self) -> int:
        """The largest n = 2k+1 of any circuit added (1 before any)."""
        return max([1, *self.counts, *(n for n, _, _ in self.diluted)])

    def max_n(self) -> int:
        """Largest n = 2k+1 the grid resolves with PER_BRANCH points per branch."""
        span = float(self.cell.max())
        return int(min(1.0 / (PER_BRANCH * span), 2.0**50)) if span > 0 else 2**50

    def _maybe_shrink(self) -> None:
        inside = self.log >= self.log.max() - DROP
        # Runs of plausible points; a run never spans two windows (their cells differ).
        edge = np.flatnonzero(np.diff(np.concatenate(([0], inside.astype(np.int8), [0]))))
        starts, stops = edge[::2], edge[1::2] - 1
        if starts.size > self.points // 64:
            return  # too many modes to give each its own window
        windows = []
        for i0, i1 in zip(starts, stops):
            pad = 2 * self.cell[i0] + (self.t[i1] - self.t[i0]) / 4
            lo, hi = max(0.0, self.t[i0] - pad), min(1.0, self.t[i1] + pad)
            if windows and lo <= windows[-1][1]:
                windows[-1] = (windows[-1][0], max(hi, windows[-1][1]))
            else:
                windows.append((lo, hi))
        old = sum(hi - lo for lo, hi in self.windows)
        new = sum(hi - lo for lo, hi in windows)
        if new < old / 4 and new > 0:
            # Keep every circuit so far resolved on the smaller grid too.
            needed = 1.1 * PER_BRANCH * self.finest_n() * new + 32 * len(windows)
            self._build(windows, int(min(max(self.points, needed), MAX_POINTS)))

    # -- data -------------------------------------------------------------------------
    def add(self, k: int, shots: int, ones: int, scale: float = 1.0, good: int = 1) -> None:
        """One circuit's counts: Q^k A, or Q^k A_s of the diluted oracle (scale, good).

        A diluted branch in t is at least as wide as Q^k A's (|dt_s/dt| <= 1), so the grid that
        resolves n for Q^k A resolves it for A_s too."""
        n = 2 * int(k) + 1
        if n > self.max_n():
            # A circuit finer than the grid (non-adaptive schedules): refine the windows
            # so each of its branches still gets PER_BRANCH points.
            finer = n / max(self.max_n(), 1)
            self._build(self.windows, int(min(self.t.size * finer * 1.1 + 64, MAX_POINTS)))
        if scale == 1.0 and good == 1:
            entry, angle = self.counts[n], self.t
        else:
            entry, angle = self.diluted[(n, float(scale), int(good))], diluted_angle(self.t, scale, good)[None, :]
        entry[0] += int(shots)
        entry[1] += int(ones)
        self.log = self.log + _loglik([n], [shots], [ones], angle)
        self._normalise()
        self._maybe_shrink()

    # -- summaries --------------------------------------------------------------------
    def mean(self) -> float:
        return float(self.w @ self.a)

    def std_t(self) -> float:
        mu = self.w @ self.t
        return float(math.sqrt(max(self.w @ (self.t * self.t) - mu * mu, 0.0)))

    def far_points(self, t_lo: float, t_hi: float, gap: float) -> np.ndarray:
        """Indices of the grid points more than `gap` widths of [t_lo, t_hi] outside it."""
        width = t_hi - t_lo
        return np.flatnonzero((self.t < t_lo - gap * width) | (self.t > t_hi + gap * width))

    def far_mode(self, t_lo: float, t_hi: float, gap: float) -> tuple[float, float, float, float]:
        """Of the grid more than `gap` widths of [t_lo, t_hi] outside it: its mass, its highest
        point (nan when empty) and its share of the posterior's second moment about the rest's
        mean; and that mean.  The share is what a far mode adds to the squared error of the mean."""
        far = np.zeros(self.t.size, dtype=bool)
        far[self.far_points(t_lo, t_hi, gap)] = True
        near = ~far
        w_near = self.w[near] / self.w[near].sum()
        t_main = float(w_near @ self.t[near])
        if not far.any():
            return 0.0, math.nan, 0.0, t_main
        index = np.flatnonzero(far)
        spread = (self.t - t_main) ** 2
        total = float(self.w @ spread)
        share = float(self.w[index] @ spread[index]) / total if total > 0 else 0.0
        return float(self.w[index].sum()), float(self.t[index[np.argmax(self.log[index])]]), share, t_main

    def cdf_t(self, x) -> np.ndarray:
        """Posterior mass below x (each grid point's mass spread over its cell)."""
        # t lies in [0, 1]: the end cells are clipped there (as in hpd_t), so no mass is below 0.
        edges = np.clip(np.concatenate(([self.t[0] - self.cell[0] / 2], self.t + self.cell / 2)), 0.0, 1.0)
        return np.interp(x, edges, np.concatenate(([0.0], np.cumsum(self.w))))

    def variance(self) -> float:
        mu = self.w @ self.a
        return float(max(self.w @ (self.a * self.a) - mu * mu, 0.0))

    def hpd(self, confidence: float) -> tuple[float, float]:
        """Hull in a of the highest-density grid set holding `confidence` of the mass.

        Each grid point stands for its cell, so the hull is widened by half a cell on
        each side (in t) before mapping to a.
        """
        lo, hi = self.hpd_t(confidence)
        return amplitude_from_angle(lo), amplitude_from_angle(hi)

    def hpd_t(self, confidence: float) -> tuple[float, float]:
        """The same hull in t = 2θ/π."""
        order = np.argsort(self.log)[::-1]  # by density, not by cell mass
        mass = np.cumsum(self.w[order])
        keep = order[: int(np.searchsorted(mass, confidence)) + 1]
        first, last = keep.min(), keep.max()
        lo = max(float(self.t[first] - self.cell[first] / 2), 0.0)
        hi = min(float(self.t[last] + self.cell[last] / 2), 1.0)
        if first == 0 and self.t[0] == 0.0:
            lo = 0.0
        if last == self.t.size - 1 and self.t[-1] == 1.0:
            hi = 1.0
        return lo, hi

    def hpd_modes(self, confidence: float) -> list[tuple[float, float, float]]:
        """The highest-density set holding `confidence` of the mass, split into its separate
        runs: (t_lo, t_hi, mass) for each, lowest t first.  Two runs are separate when a dip
        below the set's density, or the gap between two grid windows, lies between them."""
        order = np.argsort(self.log)[::-1]
        keep = np.zeros(self.t.size, dtype=bool)
        keep[order[: int(np.searchsorted(np.cumsum(self.w[order]), confidence)) + 1]] = True
        # A jump of more than a cell and a half in t: the end of one window, the start of another.
        split = np.flatnonzero(np.diff(self.t) > 1.5 * np.maximum(self.cell[:-1], self.cell[1:])) + 1
        modes = []
        for part in np.split(np.arange(self.t.size), split):
            flags = np.concatenate(([0], keep[part].astype(np.int8), [0]))
            edge = np.flatnonzero(np.diff(flags))
            for i0, i1 in zip(part[edge[::2]], part[edge[1::2] - 1]):
                lo = max(float(self.t[i0] - self.cell[i0] / 2), 0.0)
                hi = min(float(self.t[i1] + self.cell[i1] / 2), 1.0)
                modes.append((lo, hi, float(self.w[i0:i1 + 1].sum())))
        return modes

    def expected_variance(self, ns: np.ndarray) -> np.ndarray:
        """Expected posterior variance of a after one more shot of each candidate n."""
        p = 0.5 - 0.5 * np.cos(np.pi * np.mod(ns[:, None] * self.t[None, :], 2.0))
        wa = self.w * self.a
        p1 = p @ self.w
        s1 = p @ wa
        mu = wa.sum()
        second = self.w @ (self.a * self.a)
        p0 = 1.0 - p1
        with np.errstate(divide="ignore", invalid="ignore"):
            gain = np.where(p1 > 1e-300, s1 * s1 / p1, 0.0) + np.where(p0 > 1e-300, (mu - s1) ** 2 / p0, 0.0)
        return second - gain

    def expected_variance_shots(self, ns: np.ndarray, shots: int) -> np.ndarray:
        """Expected posterior variance of a after `shots` shots of each candidate n."""
        if shots == 1:
            return self.expected_variance(ns)
        p = 0.5 - 0.5 * np.cos(np.pi * np.mod(ns[:, None] * self.t[None, :], 2.0))
        h = np.arange(shots + 1, dtype=float)[:, None, None]
        # The binomial pmf in logs, coefficient included (xlogy: 0·log 0 = 0 at the branch
        # ends): the bare p^h (1-p)^(m-h) times the coefficient afterwards underflowed from a
        # few hundred shots on.
        coefficient = gammaln(shots + 1) - gammaln(h + 1) - gammaln(shots - h + 1)
        with np.errstate(divide="ignore"):
            like = np.exp(coefficient + xlogy(h, p) + xlog1py(shots - h, -p))
        z = like @ self.w                      # (shots + 1, candidates): Pr(h)
        s = like @ (self.w * self.a)           # Σ w a L_h
        with np.errstate(divide="ignore", invalid="ignore"):
            gain = np.where(z > 0, s * s / z, 0.0).sum(axis=0)
        return self.w @ (self.a * self.a) - gain


MODE_NOTE_MASS = 0.01  # posterior mass in modes away from the value that earns a note


def mode_note(post: GridPosterior, value: float, confidence: float, name: str) -> str | None:
    """A note when the posterior's HPD set at a fifth of the miss rate (99% for 95%) falls into
    separate modes and those away from the reported value hold at least MODE_NOTE_MASS of the
    mass, else None.

    The interval is the hull of all modes, so it covers the truth; the value sits in one of
    them, and an error as large as the interval is then as likely as that mass says (MLAE at
    a = 1/2, 10³ calls: errors up to 943 σ/N, sixth pass)."""
    if post.finest_n() * float(post.cell.max()) > 0.5:
        return None  # fewer than two grid points per branch of the finest circuit: no modes to name
    modes = []
    for lo, hi, mass in post.hpd_modes(1 - (1 - confidence) / 5):
        # Ripples of one fine circuit inside a broad region are one mode to the user: runs
        # closer than the wider one's width merge.
        if modes and lo - modes[-1][1] < max(hi - lo, modes[-1][1] - modes[-1][0]):
            modes[-1] = (modes[-1][0], hi, modes[-1][2] + mass)
        else:
            modes.append((lo, hi, mass))
    if len(modes) < 2:
        return None
    t = float(angle_from_amplitude(value))
    home = min(range(len(modes)), key=lambda i: max(modes[i][0] - t, t - modes[i][1], 0.0))
    away = sum(m for i, (_, _, m) in enumerate(modes) if i != home)
    if away < MODE_NOTE_MASS:
        return None
    lows = ", ".join(f"[{amplitude_from_angle(lo):.4g}, {amplitude_from_angle(hi):.4g}]" for lo, hi, _ in modes[:4])
    more = f" and {len(modes) - 4} more" if len(modes) > 4 else ""
    return (f"{name}: the posterior has {len(modes)} separate modes ({lows}{more}), aliases the circuits run "
            f"could not tell apart; {away:.1%} of its mass lies away from the value, which may be off by "
            f"as much as the interval is wide")


SMALL_BUDGET = 300  # below this, fixed few-shot schedules (MLAE, FAE) under-cover at a ≈ 1/2


def small_budget_level(confidence: float) -> float:
    """The widened level below SMALL_BUDGET calls: a tenth of the miss rate (99.5% for 95%)."""
    return 1 - (1 - confidence) / 10


def small_budget_note(name: str, calls: int, confidence: float) -> str:
    return (f"{name}: only {calls} oracle calls (< {SMALL_BUDGET}); interval widened to the "
            f"{small_budget_level(confidence):.1%} posterior level, since this schedule's "
            f"{confidence:.0%} interval under-covers at such budgets")


def posterior_estimate(post: GridPosterior, log, level: float, name: str, notes: tuple[str, ...] = ()):
    """The Estimate a posterior-driven estimator reports: the posterior mean in the HPD at `level`.

    Every shot read 0 (or 1): the maximum likelihood, a = 0 (1), is exact there, and a deterministic
    device should get it back rather than a posterior mean beside it."""
    low, high = post.hpd(level)
    value = post.mean()
    if _certain_at(log.records, 0.0):
        value, low = 0.0, 0.0
    elif _certain_at(log.records, 1.0):
        value, high = 1.0, 1.0
    return log.result(value, low, high, name, notes, posterior=post)


def _certain_at(records, t: float) -> bool:
    """Every circuit read what it reads with certainty at angle t (for Q^k A: all 0 at a = 0, all 1
    at a = 1; a diluted circuit may have no certain outcome there)."""
    for k, shots, ones, *dilution in records:
        p = float(circuit_probability(k, t, *dilution))
        if p not in (0.0, 1.0) or ones != p * shots:
            return False
    return True
