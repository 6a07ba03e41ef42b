"""Bayesian adaptive amplitude estimation: one shot at a time, k chosen from the posterior.

After every shot the posterior of θ (uniform prior, `GridPosterior`) is updated, and
the next circuit is the n = 2k+1 that maximises the expected information per oracle
call, log(Var[a] / E[Var[a] after one shot at n]) / n, over odd candidates spread
around the scale 1/σ_t the posterior supports.  The expected variance is computed on
the grid, so aliases the data cannot yet exclude count against large n: k grows only
as fast as the posterior allows, and the reported interval — the highest-posterior-
density hull at the requested confidence — widens over every alias still plausible.
This is the adaptive-k Bayesian design of Wiebe & Granade (2016, arXiv:1508.00869) for
phase estimation, applied to the sin²((2k+1)θ) likelihood of amplitude estimation.
"""
from __future__ import annotations

import math

import numpy as np

from .base import Budget, CircuitLog, Estimate, Estimator, Sampler
from .chebyshev import check_circuit
from .posterior import GridPosterior, posterior_estimate

__all__ = ["BayesianAE", "MAX_ROUNDS"]

MAX_ROUNDS = 1_000_000
CHECK_HULL = 0.99  # the hull check rounds look outside of (chebae's 1 − alias_risk up to its tenth pass)


class BayesianAE(Estimator):
    """Adaptive-k Bayesian AE with `shots` shots per circuit and `candidates` k per step."""

    name = "bae"

    def __init__(self, shots: int = 4, candidates: int = 32, spread: float = 8.0,
                 scale: float = 0.25, points: int = 1024, miss_factor: float = 0.5,
                 alias_risk: float | None = None, reach: float = 1.0,
                 lookahead: str = "shot", check: float | None = None, gap: float = 0.5,
                 share: float = 0.03):
        if shots < 1 or candidates < 2 or spread <= 1 or scale <= 0 or points < 64:
            raise ValueError("need shots >= 1, candidates >= 2, spread > 1, scale > 0, points >= 64")
        if not 0 < miss_factor <= 1:
            raise ValueError("miss_factor must lie in (0, 1]")
        # The posterior's level is an average over the prior: at a fixed a its 95% HPD
        # covered only 0.93 near the edges (a = 1e-4, 1 - 1e-4) and at a = 1/2 (500 seeds,
        # 10³ calls).  The HPD at miss_factor times the miss rate (97.5% for 95%) covered
        # >= 0.95 there at a half-width of 1.6-2.3 RMSE (docs/estimators.md).
        self.miss_factor = float(miss_factor)
        self.shots, self.candidates, self.spread = int(shots), int(candidates), float(spread)
        self.scale, self.points = float(scale), int(points)
        if alias_risk is not None and not 0 < alias_risk < 1 or reach <= 0:
            raise ValueError("alias_risk must lie in (0, 1) (or be None) and reach must be > 0")
        self.alias_risk, self.reach = alias_risk, float(reach)
        if lookahead not in ("shot", "round"):
            raise ValueError("lookahead must be 'shot' (one shot) or 'round' (the round's shots)")
        self.lookahead = lookahead
        if check is not None and not 0 < check < 1:
            raise ValueError("check must lie in (0, 1) (or be None: no check rounds)")
        if not gap >= 0 or not 0 < share <= 1:
            raise ValueError("need gap >= 0 and 0 < share <= 1")
        self.check, self.gap, self.share = (None if check is None else float(check)), float(gap), float(share)

    def _candidates(self, post: GridPosterior, left: float) -> np.ndarray:
        sigma = post.std_t()
        centre = self.scale / sigma if sigma > 0 else float(post.max_n())
        top = min(centre * self.spread, post.max_n(), left / self.shots, 2.0**50)
        if self.alias_risk is not None:
            # Chance constraint: every alias of the next circuit lies within `reach`
            # of its branch, and the posterior's 1 - alias_risk hull must fit there, so
            # the data already rule out aliases farther than that hull.
            lo, hi = post.hpd_t(1 - self.alias_risk)
            if hi > lo:
                top = max(1.0, min(top, self.reach / (hi - lo)))
        bottom = min(max(1.0, centre / self.spread), top)
        ns = np.unique(np.round((np.geomspace(bottom, max(top, 1.0), self.candidates) - 1) / 2)) * 2 + 1
        ns = ns[(ns >= 1) & (ns * self.shots <= left)]
        return ns if ns.size else np.array([1.0])

    def estimate(self, sampler: Sampler, budget: Budget) -> Estimate:
        log = CircuitLog(sampler, budget)
        post = GridPosterior(self.points)
        level = 1 - (1 - budget.confidence) * self.miss_factor
        for _ in range(MAX_ROUNDS):
            left = log.remaining()
            if left < 1:
                break
            var = post.variance()
            ns = self._candidates(post, left)
            if var <= 0:
                n = int(ns[-1])
            else:
                with np.errstate(divide="ignore"):
                    if self.lookahead == "round":
                        after = post.expected_variance_shots(ns, self.shots)
                    else:
                        after = post.expected_variance(ns)
                    rate = np.log(var / np.maximum(after, 1e-300)) / ns
                n = int(ns[int(np.argmax(rate))])
            if self.check is not None:
                # chebae's check rounds: test the strongest far mode against the main one.
                lo, hi = post.hpd_t(CHECK_HULL)
                n = check_circuit(post, lo, hi, n, self.check, self.gap, self.share) or n
            k = (n - 1) // 2
            shots = log.affordable_shots(k, self.shots)
            if shots < 1:
                break
            post.add(k, shots, log.run(k, shots))
            if budget.epsilon is not None:
                low, high = post.hpd(level)
                if budget.reached((high - low) / 2):
                    break
        return posterior_estimate(post, log, level, self.name)
