"""Iterative Amplitude Estimation (Grinko, Gacon, Zoufal, Woerner 2019, arXiv:1912.05559).

Keep an interval [t_lo, t_hi] for t = 2θ/π.  Each round picks the largest k (growing by at
least `min_ratio`) for which n·[t_lo, t_hi], n = 2k+1, lies in one monotone branch of
p = sin²(πnt/2) (the paper's FindNextK; "upper half-plane" = even branch), measures Q^k A,
and inverts a Clopper–Pearson interval on p — pooled over all shots at this k — back to t.
Each interval gets confidence 1 − alpha/T, T the most k-levels the run can reach (the
paper's T = ⌈log2(π/8ε)⌉, here also bounded through the call budget).  The paper's
"no-overshooting" shot rule is defined for its Chernoff intervals only and is not used.
"""
from __future__ import annotations

import math

from .angles import amplitude_from_angle, angle_from_amplitude, branch_of, invert_on_branch, largest_fitting_n
from .base import Budget, CircuitLog, Estimate, Estimator, Sampler
from .intervals import clopper_pearson
from .likelihood import maximize_likelihood
from .posterior import SMALL_BUDGET, GridPosterior

__all__ = ["find_next_k", "IterativeAE", "MAX_ROUNDS"]

MAX_ROUNDS = 10_000


def find_next_k(k: int, t_lo: float, t_hi: float, min_ratio: float, n_cap: float) -> int:
    """Largest k' with 2k'+1 >= min_ratio·(2k+1) whose branch holds the interval, else k."""
    n = largest_fitting_n(t_lo, t_hi, n_cap, n_floor=math.ceil(min_ratio * (2 * k + 1)))
    return k if n is None else (n - 1) // 2


class IterativeAE(Estimator):
    """IQAE with `shots` per round.

    The rounds share a failure probability min(alpha, round_alpha), split evenly over
    the T levels.  A failed round drags the estimate an error of order 1/(2k+1) away,
    which rare as it is would dominate the RMSE, so by default the rounds are held to a
    stricter level than the reported confidence (the interval then over-covers).
    Point estimate `"mle"` (default) maximises the likelihood of all rounds inside the
    final window; `"midpoint"` is the paper's.  The window is sound but, being a union
    bound at the strict level, about ±4.7σ wide; `interval="posterior"` (default)
    reports the highest-posterior-density interval of all rounds inside the window at
    the budget's confidence instead (calibrated: its width tracks the achieved error),
    and epsilon mode stops on it; `"window"` reports the window itself.
    """

    name = "iqae"

    def __init__(self, shots: int = 8, min_ratio: float = 2.0, point: str = "mle",
                 round_alpha: float = 1e-3, interval: str = "posterior", alpha_split: str = "even",
                 miss_factor: float = 0.5):
        if not 0 < miss_factor <= 1:
            raise ValueError("miss_factor must lie in (0, 1]")
        # As in bae: the posterior HPD at the budget's level covered 0.927-0.930 at
        # a = 1/2 and 0.9 (300 seeds, 10³ calls); it is reported at miss_factor × alpha.
        self.miss_factor = float(miss_factor)
        if alpha_split not in ("even", "miqae"):
            raise ValueError("alpha_split must be 'even' or 'miqae'")
        self.alpha_split = alpha_split
        if interval not in ("posterior", "window"):
            raise ValueError("interval must be 'posterior' or 'window'")
        self.interval = interval
        if shots < 1 or min_ratio <= 1 or point not in ("mle", "midpoint"):
            raise ValueError("need shots >= 1, min_ratio > 1, point in {'mle', 'midpoint'}")
        if not 0 < round_alpha < 1:
            raise ValueError("round_alpha must lie in (0, 1)")
        self.shots, self.min_ratio, self.point = int(shots), float(min_ratio), point
        self.round_alpha = float(round_alpha)

    def estimate(self, sampler: Sampler, budget: Budget) -> Estimate:
        log = CircuitLog(sampler, budget)
        total = min(budget.alpha, self.round_alpha)
        alpha = total / budget.level_bound(self.min_ratio)
        t_lo, t_hi, k = 0.0, 1.0, 0
        base_lo, base_hi = t_lo, t_hi  # interval known before this k started
        pooled_shots = pooled_ones = 0
        for _ in range(MAX_ROUNDS):
            # Cheap test first: the calibrated interval lies inside the window.
            if budget.epsilon is not None and budget.reached(self._half_width(t_lo, t_hi)) \
                    or self._calibrated_reached(log, budget, t_lo, t_hi):
                break
            next_k = find_next_k(k, t_lo, t_hi, self.min_ratio, n_cap=log.remaining())
            if next_k != k:
                k, pooled_shots, pooled_ones = next_k, 0, 0
                base_lo, base_hi = t_lo, t_hi
            shots = log.affordable_shots(k, self.shots)
            if shots < 1:
                break
            pooled_ones += log.run(k, shots)
            pooled_shots += shots
            n = 2 * k + 1
            b = branch_of(n, t_lo, t_hi)
            if b is None:  # find_next_k only returns k whose branch holds the interval
                raise AssertionError("interval left its branch")
            p_lo, p_hi = clopper_pearson(pooled_ones, pooled_shots, self._level_alpha(total, alpha, n, budget))
            new_lo, new_hi = invert_on_branch(n, b, p_lo, p_hi)
            # The pooled interval at this k supersedes the earlier ones at the same k
            # (as in the paper), so only its overlap with the interval from before this
            # k is kept.  An empty overlap means a failed interval: keep the newest.
            lo, hi = max(base_lo, new_lo), min(base_hi, new_hi)
            t_lo, t_hi = (lo, hi) if lo <= hi else (new_lo, new_hi)
        if self.interval == "window" or log.oracle_calls < SMALL_BUDGET:
            # few calls: the posterior of a handful of shots under-covers (0 ones in 32 shots at a = 1/16
            # gave [0, 0.058]); the Clopper-Pearson window is sound at any budget
            low, high = amplitude_from_angle(t_lo), amplitude_from_angle(t_hi)
            try:  # the note on separate modes looks inside the window only, as the interval does
                post = self._posterior(log, t_lo, t_hi)
            except ValueError:  # a window of one point at a branch end the data rule out
                post = None
        else:
            post = self._posterior(log, t_lo, t_hi)
            low, high = post.hpd(self._level(budget))
        if self.point == "mle":
            value = amplitude_from_angle(maximize_likelihood(log.records, t_lo, t_hi))
        else:
            value = (amplitude_from_angle(t_lo) + amplitude_from_angle(t_hi)) / 2
        return log.result(value, low, high, self.name, posterior=post)

    def _level_alpha(self, total: float, even: float, n: int, budget: Budget) -> float:
        """Failure probability of the level with n = 2k+1.

        "even": total/T on each of the T reachable levels (the paper).  "miqae": the
        split of modified IQAE (Fukuzawa et al. 2023, arXiv:2208.14612), proportional
        to n: with n growing at least min_ratio-fold, the n of all levels sum to at
        most n_cap·r/(r−1), so Σ alpha ≤ total; cheap early levels are held stricter.
        """
        if self.alpha_split == "even":
            return even
        caps = [math.pi / (4 * budget.epsilon)] if budget.epsilon is not None else []
        if budget.max_oracle_calls is not None:
            caps.append(float(budget.max_oracle_calls))
        r = self.min_ratio
        return min(total, total * n * (r - 1) / (r * max(min(caps), 1.0)))

    def _posterior(self, log, t_lo, t_hi):
        if t_hi <= t_lo:
            t_lo, t_hi = max(t_lo - 1e-12, 0.0), min(t_hi + 1e-12, 1.0)
        return GridPosterior.from_records(log.records, t_lo, t_hi)

    def _calibrated_reached(self, log, budget, t_lo, t_hi) -> bool:
        if budget.epsilon is None or self.interval == "window" or log.oracle_calls < SMALL_BUDGET:
            return False
        low, high = self._posterior(log, t_lo, t_hi).hpd(self._level(budget))
        return budget.reached((high - low) / 2)

    def _level(self, budget: Budget) -> float:
        return 1 - budget.alpha * self.miss_factor

    @staticmethod
    def _half_width(t_lo: float, t_hi: float) -> float:
        return (amplitude_from_angle(t_hi) - amplitude_from_angle(t_lo)) / 2
