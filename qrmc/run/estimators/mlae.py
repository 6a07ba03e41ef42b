"""Maximum Likelihood Amplitude Estimation (Suzuki et al. 2020, arXiv:1904.10246).

Run Q^k A for a fixed schedule of k, maximise the joint binomial likelihood over θ
globally (grid one Fisher width apart, then bounded Brent on the best peaks) and report
the posterior HPD at half the miss rate (or the likelihood-ratio interval).  The Fisher information of p = sin²((2k+1)θ) is
4·shots·(2k+1)² whatever θ is; it sizes the grid and plans the epsilon stop.
"""
from __future__ import annotations

import itertools
import math

from .angles import HALF_PI, amplitude_from_angle
from .base import Budget, CircuitLog, Estimate, Estimator, Sampler, circuit_cost
from .intervals import two_sided_z
from .likelihood import fisher_sigma, likelihood_region
from .posterior import GridPosterior, SMALL_BUDGET, small_budget_level, small_budget_note

__all__ = ["schedule_ks", "MaximumLikelihoodAE", "MAX_K", "MAX_LINEAR", "MAX_LEVELS"]

MAX_K = 2**40
MAX_LINEAR = 100_000
MAX_LEVELS = 1_000_000  # epsilon mode: levels run at most (the plan repeats)


def schedule_ks(kind: str, ratio: float = 2.0, k_max: int = MAX_K) -> list[int]:
    """k of every level up to k_max; ratio 2 gives the paper's EIS 0, 1, 2, 4, 8, ..."""
    if kind == "linear":  # paper's LIS: 0, 1, 2, 3, ... (capped: n² Fisher grows slowly)
        return list(range(min(k_max, MAX_LINEAR) + 1))
    if kind != "exponential":
        raise ValueError(f"unknown schedule {kind!r}; use 'exponential' or 'linear'")
    ks, j = [0], 1
    while ks[-1] < k_max:
        ks.append(max(ks[-1] + 1, round(ratio ** (j - 1))))
        j += 1
    return ks


class MaximumLikelihoodAE(Estimator):
    """MLAE; level j of the planned levels 0..J gets shots + extra·log2(n_J/n_j) shots.

    With n = 2k+1 growing by `ratio` per level and m shots each, the Cramér–Rao value of
    C = RMSE·N/sqrt(a(1−a)) is sqrt(m·(ratio+1)/(ratio−1)): √(3m) for the paper's
    ratio 2.  Few shots with ratio 2 let the maximum jump to an alias of the newest
    level (n·Δt ≈ 1); a ratio of 1.2 keeps the previous levels sharp enough to rule
    most aliases out with only 2 shots a level (a run in a few hundred still picks one;
    docs/estimators.md).  The cheap early levels get more shots
    because an alias chosen there costs an error of order 1/n, which would dominate the
    RMSE (the taper of robust phase estimation, Kimmel, Low & Yoder 2015).  J is the
    largest level whose plan fits the call budget, or the first whose predicted
    half-width reaches epsilon; a budget's leftover calls go to one partial level J + 1.
    In epsilon mode the planned levels repeat until the interval is narrow enough.
    `schedule="linear"` gives the paper's LIS, k = 0, 1, 2, ...
    """

    name = "mlae"
    design = 2  # sixth pass: the planned levels repeat in epsilon mode; the 97.5% HPD

    def __init__(self, schedule: str = "exponential", shots: int = 2, extra: float = 1.0,
                 ratio: float = 1.2, interval: str = "posterior", miss_factor: float = 0.5):
        if interval not in ("posterior", "likelihood-ratio"):
            raise ValueError("interval must be 'posterior' or 'likelihood-ratio'")
        if not 0 < miss_factor <= 1:
            raise ValueError("miss_factor must lie in (0, 1]")
        # The posterior's level is an average over the prior; at a = 1/2 its 95% HPD
        # covered 0.937 of 300 runs at 10³ calls.  As bae: the HPD at half the miss rate.
        self.interval, self.miss_factor = interval, float(miss_factor)
        if shots < 1 or extra < 0 or ratio <= 1:
            raise ValueError("need shots >= 1, extra >= 0 and ratio > 1")
        self.ks = schedule_ks(schedule, ratio)
        self.schedule, self.shots, self.extra, self.ratio = schedule, int(shots), extra, ratio

    def plan(self, last: int) -> list[tuple[int, int]]:
        """(k, shots) for levels 0..last; extra shots per octave below the last level."""
        top = 2 * self.ks[last] + 1
        return [(k, self.shots + round(self.extra * math.log2(top / (2 * k + 1))))
                for k in self.ks[:last + 1]]

    def last_level(self, budget: Budget, z: float) -> tuple[int, bool]:
        """J, and whether epsilon (rather than the call budget) set it."""
        for last in range(len(self.ks) - 1):
            plan = self.plan(last + 1)
            if budget.max_oracle_calls is not None and \
                    sum(circuit_cost(k, m) for k, m in plan) > budget.max_oracle_calls:
                return last, False
            # Predicted half-width with the steepest da/dθ = 1: never optimistic.
            if budget.epsilon is not None and \
                    z * HALF_PI * fisher_sigma([(k, m, 0) for k, m in self.plan(last)]) <= budget.epsilon:
                return last, True
        return len(self.ks) - 1, False

    def estimate(self, sampler: Sampler, budget: Budget) -> Estimate:
        log = CircuitLog(sampler, budget)
        z = two_sided_z(budget.confidence)
        level = 1 - budget.alpha * self.miss_factor
        small = small_budget_level(budget.confidence)
        last, by_epsilon = self.last_level(budget, z)
        plan = self.plan(last)
        if not by_epsilon:
            # A budget's leftover calls go to the next levels, the first that does not fit
            # whole being shrunk and last (also with an epsilon the budget cannot reach).
            steps = iter(plan + [(k, self.shots) for k in self.ks[last + 1:]])
        else:
            # Past the plan the interval is wider than the Fisher information predicts: aliases
            # the data cannot exclude (every circuit is a coin flip at a = 1/2).  Finer levels
            # would add aliases of their own; the planned levels again remove them (the old
            # continuation covered 0.835 at epsilon 0.1, a = 1/2, 1,000 seeds).
            steps = itertools.chain.from_iterable(itertools.repeat(plan))
        post = GridPosterior()
        notes = ()
        for count, (k, wanted) in enumerate(steps):
            if count == MAX_LEVELS:
                # A device whose counts fit no amplitude can keep the interval wide for ever.
                notes = (f"{self.name}: stopped after {MAX_LEVELS:,} levels without reaching epsilon",)
                break
            shots = log.affordable_shots(k, wanted)
            if shots < 1:
                break
            post.add(k, shots, log.run(k, shots))
            if budget.epsilon is not None:
                low, high = self._bounds(post, log, level, small, z)
                if budget.reached((high - low) / 2):
                    break
            if shots < wanted:  # the partial level used up the budget
                break
        low, high = self._bounds(post, log, level, small, z)
        t_hat = likelihood_region(log.records, 0.0, 1.0, z * z / 2)[0]
        if log.oracle_calls < SMALL_BUDGET:
            notes += (small_budget_note(self.name, log.oracle_calls, budget.confidence),)
        return log.result(amplitude_from_angle(t_hat), low, high, self.name, notes, posterior=post)

    def _bounds(self, post: GridPosterior, log: CircuitLog, level: float, small: float, z: float):
        """The interval on a, both to stop on and to report."""
        if log.oracle_calls < SMALL_BUDGET:
            # The few-shot schedule under-covers at a ≈ 1/2 there: the widened level.
            return post.hpd(small)
        if self.interval == "likelihood-ratio":
            # {t : 2(log L̂ − log L(t)) <= z²}, hull over every peak inside (the old interval).
            _, low, high = likelihood_region(log.records, 0.0, 1.0, z * z / 2)
            return amplitude_from_angle(low), amplitude_from_angle(high)
        return post.hpd(level)
