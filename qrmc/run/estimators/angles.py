"""Angle conventions shared by the estimators.

The amplitude a = sin²θ with θ ∈ [0, π/2] is stored as the *quarter-turn fraction*
t = 2θ/π ∈ [0, 1].  The circuit Q^k A (n = 2k + 1) then measures one with probability
p = sin²(π·n·t/2), whose monotone branches are the unit intervals [b, b + 1] of n·t:
p rises on even b and falls on odd b.  Branch boundaries are integers, so a = 0 (t = 0)
and a = 1 (t = 1) are represented exactly instead of depending on how π/2 rounds.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["amplitude_from_angle", "angle_from_amplitude", "circuit_probability", "diluted_angle", "dilution_efficiency",
           "folded_phase", "information", "prob_one", "branch_of", "branch_holds", "largest_fitting_n", "invert_on_branch",
           "HALF_PI"]

HALF_PI = np.pi / 2


def amplitude_from_angle(t):
    """a = sin²(πt/2), exact at t = 0 and t = 1 (cos form on the upper half)."""
    t = np.clip(np.asarray(t, dtype=float), 0.0, 1.0)
    value = np.where(t <= 0.5, np.sin(HALF_PI * t) ** 2, np.cos(HALF_PI * (1.0 - t)) ** 2)
    return float(value) if value.ndim == 0 else value


def angle_from_amplitude(a):
    """t = 2θ/π with θ = asin(√a); atan2 keeps it finite and exact at a = 0 and 1."""
    a = np.clip(np.asarray(a, dtype=float), 0.0, 1.0)
    value = np.arctan2(np.sqrt(a), np.sqrt(1.0 - a)) / HALF_PI
    return float(value) if value.ndim == 0 else value


def folded_phase(n, t):
    """n·t reduced to [0, 1] using the period 2 and mirror symmetry of sin²(πx/2)."""
    x = np.mod(n * np.asarray(t, dtype=float), 2.0)
    return np.minimum(x, 2.0 - x)


def prob_one(k, t):
    """Pr(objective qubit = 1) after Q^k A for angle fraction t."""
    return amplitude_from_angle(folded_phase(2 * k + 1, t))


def diluted_angle(t, scale: float, good: int):
    """t_s of the diluted oracle A_s (`grover.diluted_oracle`): sin²(πt_s/2) = scale·a (good = 1)
    or scale·(1 − a) (good = 0).  1 − a is taken as sin²(π(1 − t)/2), exact near a = 1."""
    t = np.asarray(t, dtype=float)
    return angle_from_amplitude(scale * amplitude_from_angle(t if good else 1.0 - t))


def dilution_efficiency(scale: float, good: int, a: float) -> float:
    """Information about a per call of Q^k A_s relative to Q^k A at the same n:
    scale(1 − a)/(1 − scale·a) for good = 1, scale·a/(1 − scale(1 − a)) for good = 0."""
    if not good:
        a = 1.0 - a
    return scale * (1.0 - a) / (1.0 - scale * a)


def information(records, a: float) -> float:
    """Fisher information about a of the records at the true a, in units of 1/(a(1 − a)):
    Σ shots·n² (times `dilution_efficiency` for a diluted circuit).  mean calls · sqrt(mean 1/info)
    over runs is the C an efficient estimator reaches on the circuits chosen."""
    total = 0.0
    for k, shots, _, *dilution in records:
        total += shots * (2 * k + 1) ** 2 * (dilution_efficiency(*dilution, a) if dilution else 1.0)
    return total


def circuit_probability(k: int, t, scale: float = 1.0, good: int = 1):
    """Pr(objective = 1) of Q^k A (scale 1, good 1) or of Q^k A_s for the diluted oracle."""
    plain = scale == 1.0 and good == 1
    return amplitude_from_angle(folded_phase(2 * k + 1, t if plain else diluted_angle(t, scale, good)))


def branch_of(n: int, t_lo: float, t_hi: float) -> int | None:
    """Branch b with n·[t_lo, t_hi] ⊂ [b, b+1], or None if the interval straddles one."""
    b = math.floor(n * t_lo)
    return b if n * t_hi <= b + 1 else None


def branch_holds(ns, t_lo: float, t_hi: float, slack: float = 0.0):
    """Elementwise over the odd ns: whether n·[t_lo, t_hi] lies inside [b − slack, b + 1 + slack] for
    an integer b, b the highest branch whose lower end is within slack of n·t_lo."""
    return ns * t_hi <= np.floor(ns * t_lo + slack) + 1 + slack


def largest_fitting_n(t_lo: float, t_hi: float, n_cap: float, slack: float = 0.0, n_floor: int = 3) -> int | None:
    """Largest odd n in [n_floor, n_cap] with n·[t_lo, t_hi] inside [b − slack, b + 1 + slack]
    for an integer b, or None.  Scanned top-down in vectorised chunks."""
    width = t_hi - t_lo
    n_max = int(min(n_cap, (1.0 + 2 * slack) / width if width > 0 else math.inf, 2.0**52))
    n_top = n_max if n_max % 2 == 1 else n_max - 1
    while n_top >= n_floor:
        ns = np.arange(n_top, max(n_floor, n_top - 16384) - 1, -2, dtype=float)
        fits = branch_holds(ns, t_lo, t_hi, slack)
        if fits.any():
            return int(ns[np.argmax(fits)])
        n_top = int(ns[-1]) - 2
    return None


def invert_on_branch(n: int, b: int, p_lo: float, p_hi: float) -> tuple[float, float]:
    """t-interval on branch b where p = sin²(πnt/2) lies in [p_lo, p_hi]."""
    u_lo, u_hi = angle_from_amplitude(p_lo), angle_from_amplitude(p_hi)
    if b % 2 == 0:  # p rises with t
        return (b + u_lo) / n, (b + u_hi) / n
    return (b + 1 - u_hi) / n, (b + 1 - u_lo) / n
