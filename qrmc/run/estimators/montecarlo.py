"""Classical Monte Carlo: shots of A alone (k = 0), the O(1/sqrt(N)) baseline."""
from __future__ import annotations

import math

from .base import Budget, CircuitLog, Estimate, Estimator, Sampler
from .intervals import binomial_interval

__all__ = ["MonteCarlo", "MAX_ROUNDS", "RESERVE", "shots_for_half_width"]

MAX_ROUNDS = 64
RESERVE = 0.01       # the share of the miss rate kept for the stages after the first final one
MAX_SHOTS = 2**62


def shots_for_half_width(bounds, p: float, epsilon: float, alpha: float) -> int:
    """Fewest shots n (to within one part in 64) whose interval at `alpha` is at most 2·epsilon
    wide for ones = round(n·p) and its two neighbours (the width is not quite monotone in the
    ones: at p = 1/2 the neighbours are 1.6% of the outcomes of 10⁴ shots)."""
    def wide(n: int) -> bool:
        centre = round(n * p)
        for ones in {min(n, max(0, centre + d)) for d in (-1, 0, 1)}:
            low, high = bounds(ones, n, alpha)
            if (high - low) / 2 > epsilon:
                return True
        return False

    hi = 1
    while wide(hi) and hi < MAX_SHOTS:
        hi *= 2
    lo = hi // 2
    while hi - lo > max(1, lo // 64):  # the half-width is not quite monotone in n: any fit will do
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if wide(mid) else (lo, mid)
    return hi


class MonteCarlo(Estimator):
    """Estimate ones/shots with a Clopper–Pearson (default) or Wilson interval.

    With a call budget every call is one shot.  With epsilon, pilot shots (doubling batches
    from `batch`) only bound p(1 − p); then a final stage of fresh shots, as many as the
    pilot's bound says an interval at most 2·epsilon wide needs, gives value and interval.
    The final stage's shots are drawn after its size is fixed, so its interval holds its
    level; should it still be too wide (its ones nearer 1/2 than the pilot's bound) another
    fresh stage follows, at RESERVE times the level's miss rate, so all stages together miss
    at most the budget's rate.  Stopping on the interval of all shots as they come (the design
    before the seventh pass) picks the runs whose interval happens to be narrow: 0.941 exact
    coverage at a = 1/2, epsilon 0.1 (benchmarks/mc_coverage.py).  A call budget below what
    epsilon needs at a = 1/2 makes the run the budget's: one interval of all its shots.
    """

    name = "mc"
    design = 2  # 2: epsilon mode in a pilot and fresh final stages (seventh pass)

    def __init__(self, interval: str = "clopper-pearson", batch: int = 100):
        self._bounds = binomial_interval(interval)
        self.interval = interval
        if batch < 1:
            raise ValueError("batch must be >= 1")
        self.batch = int(batch)

    def estimate(self, sampler: Sampler, budget: Budget) -> Estimate:
        log = CircuitLog(sampler, budget)
        if budget.epsilon is not None:
            level = budget.alpha * (1 - RESERVE)
            worst = self._needed(0.5, 0.5, budget.epsilon, level)
            if budget.max_oracle_calls is None or budget.max_oracle_calls >= self._pilot(worst) + worst:
                return self._stages(log, budget, level, worst)
            # A budget too small for epsilon at a = 1/2: the run is the budget's, one interval of
            # all its shots, rather than a pilot thrown away and a final stage cut short.
        shots = log.affordable_shots(0, budget.max_oracle_calls)
        ones = log.run(0, shots)
        low, high = self._bounds(ones, shots, budget.alpha)
        return log.result(ones / shots, low, high, self.name)

    def _pilot(self, worst: int) -> int:
        return max(1, min(self.batch, math.ceil(worst / 4)))

    def _needed(self, low: float, high: float, epsilon: float, alpha: float) -> int:
        """Shots a stage needs if p were the point of [low, high] nearest 1/2 (widest interval)."""
        return shots_for_half_width(self._bounds, min(max(0.5, low), high), epsilon, alpha)

    def _stages(self, log: CircuitLog, budget: Budget, level: float, worst: int) -> Estimate:
        epsilon, alpha = budget.epsilon, budget.alpha
        # The pilot's interval only sizes the final stage, at a tenth of the miss rate: the final
        # stage's ones then rarely lie nearer 1/2 than its end (2.3% of the runs at a = 0.1,
        # epsilon 0.01, with the budget's own rate; each such run needs another stage).
        bound = alpha / 10
        shots = self._pilot(worst)  # the budget holds it and a final stage of `worst` shots
        ones = log.run(0, shots)
        low, high = self._bounds(ones, shots, bound)
        for _ in range(MAX_ROUNDS):
            # Pilot batches double, pooled, while the next is expected to save the final stage
            # more shots than it costs (its interval's end nearest 1/2 moving 1/sqrt(2) closer to
            # the estimate), and the budget keeps room for the final stage after it.
            need = self._needed(low, high, epsilon, level)
            near = min(max(0.5, low), high)
            guess = ones / shots + (near - ones / shots) / math.sqrt(2)
            if shots + self._needed(guess, guess, epsilon, level) >= need or log.remaining() - shots < need:
                break
            ones += log.run(0, shots)
            shots *= 2
            low, high = self._bounds(ones, shots, bound)
        value, notes = ones / shots, ()
        for _ in range(MAX_ROUNDS):
            need = self._needed(low, high, epsilon, level)
            take = log.affordable_shots(0, need)
            if take < 1:  # a budget spent on stages that stayed too wide: the last one stands
                break
            ones = log.run(0, take)
            value = ones / take
            low, high = self._bounds(ones, take, level)
            if take < need:
                notes = (f"{self.name}: the call budget cut the last stage to {take} of {need} shots, so its "
                         f"interval may be wider than epsilon",)
                break
            if (high - low) / 2 <= epsilon:
                break
            level *= RESERVE
        return log.result(value, low, high, self.name, notes)
