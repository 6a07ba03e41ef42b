"""Classical Monte Carlo: shots of A alone (k = 0), the O(1/sqrt(N)) baseline."""
from __future__ import annotations

from .base import Budget, CircuitLog, Estimate, Estimator, Sampler
from .intervals import binomial_interval

__all__ = ["MonteCarlo", "MAX_ROUNDS"]

MAX_ROUNDS = 64


class MonteCarlo(Estimator):
    """Estimate ones/shots with a Clopper–Pearson (default) or Wilson interval.

    With a call budget every call is one shot.  With epsilon the shots come in doubling
    batches (first `batch`) until the interval's half-width reaches epsilon; the
    sequential stop makes the interval slightly optimistic, as any such rule does.
    """

    name = "mc"

    def __init__(self, interval: str = "clopper-pearson", batch: int = 100):
        self._bounds = binomial_interval(interval)
        self.interval = interval
        if batch < 1:
            raise ValueError("batch must be >= 1")
        self.batch = int(batch)

    def estimate(self, sampler: Sampler, budget: Budget) -> Estimate:
        log = CircuitLog(sampler, budget)
        shots = ones = 0
        wanted = self.batch if budget.epsilon is not None else budget.max_oracle_calls
        for _ in range(MAX_ROUNDS):
            take = log.affordable_shots(0, wanted)
            if take < 1:
                break
            ones += log.run(0, take)
            shots += take
            low, high = self._bounds(ones, shots, budget.alpha)
            if budget.epsilon is None or budget.reached((high - low) / 2):
                break
            wanted = shots  # doubling
        return log.result(ones / shots, low, high, self.name)
