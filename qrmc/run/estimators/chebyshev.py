"""Chebyshev-AE-style estimator: the largest circuit whose one branch holds the interval.

ChebAE (Rall & Fuller 2023, "Amplitude estimation from quantum signal processing",
Quantum 7, 937) picks, at every step, the highest odd degree n for which the current
confidence interval maps into one monotone piece of the measured Chebyshev polynomial
p = sin²(πnt/2) — any odd n, not one that must grow by a fixed ratio as in IQAE — and
combines the data of all degrees into the interval.  Here the interval is the
posterior's 1 − `alias_risk` HPD of all circuits so far (`GridPosterior`), the branch
test is IQAE's `find_next_k`, `shots` shots are taken per step, and the reported
value and interval are those of `bae` (posterior mean, HPD at `miss_factor` × the miss
rate).  It is bae with the rate criterion replaced by ChebAE's rule, so the two can be
compared on the same seeds.

`reserve` keeps that fraction of the calls at n = 1, the one circuit without aliases: a
run whose first dozen coin flips all agree (1 in 2,000 at a = 1/2) otherwise settles on
a far alias for good, since every later circuit is chosen around it (955 σ/N in 1,000
seeds at 10³ calls without it; docs/estimators.md).  `jitter` and `risk_floor` are
variants studied and not kept (same page).
"""
from __future__ import annotations

import math

from .base import Budget, CircuitLog, Estimate, Estimator, Sampler
from .iqae import find_next_k
from .posterior import GridPosterior, posterior_estimate

__all__ = ["ChebyshevAE", "MAX_ROUNDS"]

MAX_ROUNDS = 1_000_000
GOLDEN = (math.sqrt(5) - 1) / 2


class ChebyshevAE(Estimator):
    """Largest odd n whose monotone branch holds the posterior's 1 − alias_risk hull."""

    name = "chebae"

    def __init__(self, shots: int = 4, alias_risk: float = 1e-2, points: int = 1024,
                 miss_factor: float = 0.5, jitter: float = 0.0, risk_floor: float | None = None,
                 reserve: float = 0.02):
        if shots < 1 or points < 64 or not 0 < alias_risk < 1 or not 0 < miss_factor <= 1:
            raise ValueError("need shots >= 1, points >= 64, 0 < alias_risk < 1, 0 < miss_factor <= 1")
        if not 0 <= jitter < 1:
            raise ValueError("jitter must lie in [0, 1)")
        self.shots, self.alias_risk = int(shots), float(alias_risk)
        self.points, self.miss_factor = int(points), float(miss_factor)
        self.jitter = float(jitter)
        if risk_floor is not None and not 0 < risk_floor <= alias_risk:
            raise ValueError("risk_floor must lie in (0, alias_risk] (or be None)")
        self.risk_floor = risk_floor
        if not 0 <= reserve < 1:
            raise ValueError("reserve must lie in [0, 1)")
        self.reserve = float(reserve)

    def estimate(self, sampler: Sampler, budget: Budget) -> Estimate:
        log = CircuitLog(sampler, budget)
        post = GridPosterior(self.points)
        level = 1 - budget.alpha * self.miss_factor
        n_used, at_one = 1, 0
        for step in range(MAX_ROUNDS):
            left = log.remaining()
            if left < 1:
                break
            risk = self.alias_risk
            if self.risk_floor is not None:
                # An alias taken at n costs an error ~1/n: hold small-n steps stricter.
                risk = min(risk, self.risk_floor * n_used)
            lo, hi = post.hpd_t(1 - risk)
            cap = min(left / self.shots, post.max_n())
            if self.jitter:
                # Cap n at a fraction 1 − jitter·u of the largest fitting n, u a golden-ratio
                # sequence (deterministic), so successive n do not share aliases.
                top = 2 * find_next_k(0, lo, hi, 1.0, n_cap=max(cap, 1.0)) + 1
                cap = max(1.0, top * (1 - self.jitter * ((step * GOLDEN) % 1.0)))
            k = find_next_k(0, lo, hi, 1.0, n_cap=max(cap, 1.0))
            if k and at_one < self.reserve * (log.oracle_calls + (2 * k + 1) * self.shots):
                # Keep a fraction of the calls at n = 1, which has no aliases: a run that
                # settled early on a far alias (a dozen equal coin flips) is pulled back.
                k = 0
            shots = log.affordable_shots(k, self.shots)
            if shots < 1:
                k, shots = 0, log.affordable_shots(0, self.shots)  # the rest at n = 1
            post.add(k, shots, log.run(k, shots))
            n_used = max(n_used, 2 * k + 1)
            at_one += shots if k == 0 else 0
            if budget.epsilon is not None:
                low, high = post.hpd(level)
                if budget.reached((high - low) / 2):
                    break
        return posterior_estimate(post, log, level, self.name)
