"""Faster Amplitude Estimation (Nakaji 2020, arXiv:2003.02417).

The paper doubles the Grover power, k = 0, 1, 2, 4, ..., in two stages:

1. while the next circuit's phase is known to lie in one monotone branch of
   p = sin²((2k+1)θ), one circuit per level suffices: its interval on p inverts to θ;
2. from then on each level runs a pair, Q^k A and Q^(k+d) A.  The second is shifted by
   4dθ, which with a good d is near ±π/2, so together they measure cosine and sine of
   the phase and pin it down modulo a full period — k can keep doubling.

Changes, for generality and efficiency:
- stage 1 accepts any branch, not only the first: the paper needs θ small, which
  qiskit meets by rescaling a by 1/16 with an extra qubit; no such qubit exists here,
  and the rescaling alone costs a factor ~4 in error;
- d is chosen per level among 1..k (paper: fixed when stage 1 ends) as the one that
  best separates the window's points from their mirror aliases (`pick_shift`), so a
  near 1/2, where 4dθ ≈ dπ spoils the paper's rule for every d, still gets a useful pair;
- a level that must be repeated moves to k + 1: the same pair again would keep its
  likelihood peaks, a wrong one included, where they are;
- intervals are Clopper–Pearson (stage 1) and likelihood-ratio (stage 2) rather than
  Chernoff: the Chernoff shot counts are what make the paper's constant large;
- the stage-2 window is the likelihood-ratio region of all circuits, not ±π/3 around
  one pair's phase, and a level is repeated when that region is still too wide;
- the point estimate maximises the likelihood of all circuits in the final window.
"""
from __future__ import annotations

import math

import numpy as np

from .angles import amplitude_from_angle, branch_of, invert_on_branch, prob_one
from .base import Budget, CircuitLog, Estimate, Estimator, Sampler
from .intervals import clopper_pearson, two_sided_z
from .likelihood import likelihood_region
from .posterior import GridPosterior, SMALL_BUDGET, small_budget_level, small_budget_note

__all__ = ["pick_shift", "FasterAE", "MAX_ROUNDS"]

MAX_ROUNDS = 10_000


def pick_shift(k: int, t_lo: float, t_hi: float, grid: int = 33) -> int:
    """d in 1..k that best tells the window's points from their mirror aliases.

    One circuit n = 2k+1 cannot tell t from its mirror image about a branch boundary,
    n·t' = 2c − n·t.  The partner n + 2d separates the pair by |p(t) − p(t')|; d is
    the one whose worst separation over the window's (point, alias) pairs is largest,
    aliases closer than a quarter branch aside (later levels resolve those).  The
    paper's rule, |sin 4dθ| near 1, is this criterion for small windows and fails at
    θ near π/4, where sin 4dθ ≈ 0 for every small d.  Without a mirror pair in the
    window that rule decides (smallest d on ties).
    """
    n = 2 * k + 1
    d = np.arange(1, max(k, 1) + 1)
    t = np.linspace(t_lo, t_hi, grid)
    alias = np.concatenate([(2 * np.floor(n * t) - n * t) / n, (2 * np.ceil(n * t) - n * t) / n])
    point = np.concatenate([t, t])
    keep = (alias >= t_lo) & (alias <= t_hi) & (np.abs(alias - point) >= 0.25 / n)
    if keep.any():
        partner = k + d[:, None]
        gap = np.abs(prob_one(partner, point[keep]) - prob_one(partner, alias[keep]))
        worst = gap.min(axis=1)
    else:
        # 4dθ = π·(2d·t): in units of π the shift runs over [2d·t_lo, 2d·t_hi].
        y_lo, y_hi = 2 * d * t_lo, 2 * d * t_hi
        worst = np.minimum(np.abs(np.sin(np.pi * y_lo)), np.abs(np.sin(np.pi * y_hi)))
        worst[np.floor(y_hi) > np.floor(y_lo)] = 0.0  # a multiple of π, where sin = 0, inside
    return int(d[np.argmax(worst)])


class FasterAE(Estimator):
    """FAE with `first_shots` per stage-1 circuit and `second_shots` per stage-2 circuit.

    Every level's interval is held to a strict shared failure probability
    min(alpha, round_alpha): a rare failed level would otherwise drag the estimate by
    ~1/(2k+1) and dominate the RMSE.  The level is far stricter than its nominal
    meaning because Wilks' χ² law does not hold for a few shots on a multimodal
    likelihood: at a = 1/2 (every circuit a coin flip) round_alpha = 1e-3 or 1e-6 still
    lost the truth in about 1 run in 100, with errors of 100-1300 σ/N; 1e-9 did not
    (200 seeds per point, a in {0.01, 0.19, 0.3, 0.5, 0.9}, N up to 3·10⁴).  Stage 1 uses Clopper–Pearson intervals.  In
    stage 2 the window is the likelihood-ratio region of all circuits so far inside
    the previous window; k doubles once that window spans at most `next_width`
    branches of the next circuit (a pair is unambiguous below 2, a full period; the
    paper's ±π/3 window gives 4/3), otherwise the level is repeated.  Early, cheap
    levels get `extra` more shots per octave below the last planned level.  The
    reported interval is the likelihood-ratio interval at the budget's confidence.
    """

    name = "fae"

    def __init__(self, first_shots: int = 16, second_shots: int = 2, extra: float = 0.5,
                 round_alpha: float = 1e-9, next_width: float = 1.75, interval: str = "posterior",
                 miss_factor: float = 0.5):
        if not 0 < miss_factor <= 1:
            raise ValueError("miss_factor must lie in (0, 1]")
        # As in bae: the posterior HPD at the budget's level covered 0.927 at a = 1/2
        # (300 seeds, 10³ calls); it is reported at miss_factor × the miss rate.
        self.miss_factor = float(miss_factor)
        if interval not in ("posterior", "likelihood-ratio"):
            raise ValueError("interval must be 'posterior' or 'likelihood-ratio'")
        self.interval = interval
        if first_shots < 1 or second_shots < 1 or extra < 0 or not 0 < round_alpha < 1:
            raise ValueError("need shots >= 1, extra >= 0 and 0 < round_alpha < 1")
        self.first_shots, self.second_shots = int(first_shots), int(second_shots)
        self.extra, self.round_alpha = float(extra), float(round_alpha)
        self.next_width = float(next_width)

    def _top_n(self, budget: Budget) -> float:
        """n = 2k+1 of the last planned level: the largest doubling k whose planned pairs
        (and the stage-1 level at k = 0) fit the budget; 1/epsilon bounds it too."""
        cap = math.inf if budget.epsilon is None else 1 / budget.epsilon
        if budget.max_oracle_calls is None:
            return max(cap, 1.0)
        top = 1
        while 2 * (2 * top) + 1 <= cap:
            trial = 2 * (2 * top) + 1
            cost = self._shots(self.first_shots, 1, trial)
            k = 1
            while 2 * k + 1 <= trial:
                cost += 2 * (2 * k + 2) * self._shots(self.second_shots, 2 * k + 1, trial)
                k *= 2
            if cost > budget.max_oracle_calls:
                break
            top = trial
        return float(top)

    def _shots(self, base: int, n: int, top_n: float) -> int:
        return base + round(self.extra * math.log2(max(top_n / n, 1.0)))

    def estimate(self, sampler: Sampler, budget: Budget) -> Estimate:
        log = CircuitLog(sampler, budget)
        round_alpha = min(budget.alpha, self.round_alpha) / (2 * budget.level_bound(2.0))
        strict_drop = two_sided_z(1 - round_alpha) ** 2 / 2
        final_drop = two_sided_z(budget.confidence) ** 2 / 2
        top_n = self._top_n(budget)
        lo, hi, k, first_stage = 0.0, 1.0, 0, True
        for _ in range(MAX_ROUNDS):
            n = 2 * k + 1
            branch = branch_of(n, lo, hi)
            first_stage = first_stage and branch is not None
            if first_stage:
                wanted = [(k, self._shots(self.first_shots, n, top_n))]
            else:
                m = self._shots(self.second_shots, n, top_n)
                wanted = [(k, m), (k + pick_shift(k, lo, hi), m)]
            plan = self._fit(log, wanted)
            if not plan:
                break
            ones = [log.run(kk, m) for kk, m in plan]
            if first_stage:
                new = invert_on_branch(n, branch, *clopper_pearson(ones[0], plan[0][1], round_alpha))
                # An empty overlap means a failed level: trust the newest data then.
                lo, hi = (max(lo, new[0]), min(hi, new[1])) if new[0] <= hi and new[1] >= lo else new
            else:
                _, lo, hi = likelihood_region(log.records, lo, hi, strict_drop)
            if budget.epsilon is not None and \
                    budget.reached(self._interval(log, lo, hi, final_drop, budget.confidence)[3]):
                break
            if plan != wanted:
                break  # a shrunken level used up the budget
            doubled = max(1, 2 * k)
            if first_stage or (2 * doubled + 1) * (hi - lo) <= self.next_width:
                k = doubled
            else:
                # Repeating the same pair keeps its likelihood peaks where they are, a wrong
                # one included; a neighbouring k moves the aliases and lets the data decide.
                k += 1
        post = GridPosterior.from_records(log.records)  # for the interval and the note on modes
        t_hat, low, high, _ = self._interval(log, lo, hi, final_drop, budget.confidence, post)
        notes = ()
        if log.oracle_calls < SMALL_BUDGET:
            notes = (small_budget_note(self.name, log.oracle_calls, budget.confidence),)
        return log.result(amplitude_from_angle(t_hat), low, high, self.name, notes, posterior=post)

    def _interval(self, log: CircuitLog, lo: float, hi: float, drop: float, confidence: float,
                  post: GridPosterior | None = None):
        """(t̂, a_low, a_high, half-width in a) of the interval reported at `confidence`;
        `post`: the posterior of all of log's records, when already built."""
        t_hat, ci_lo, ci_hi = likelihood_region(log.records, lo, hi, drop)
        low, high = amplitude_from_angle(ci_lo), amplitude_from_angle(ci_hi)
        if post is None and (self.interval == "posterior" or log.oracle_calls < SMALL_BUDGET):
            post = GridPosterior.from_records(log.records)
        if self.interval == "posterior":
            low, high = post.hpd(1 - (1 - confidence) * self.miss_factor)
        if log.oracle_calls < SMALL_BUDGET:  # what will be reported: epsilon must hold for it
            low, high = post.hpd(small_budget_level(confidence))
        return t_hat, low, high, (high - low) / 2

    @staticmethod
    def _fit(log: CircuitLog, plan):
        """Shrink the level's shots to the budget: the pair first, then one circuit."""
        left = log.remaining()
        if left == math.inf:
            return plan
        shots = int(left // sum(2 * kk + 1 for kk, _ in plan))
        if shots >= 1:
            return [(kk, min(m, shots)) for kk, m in plan]
        k, m = plan[0]
        single = log.affordable_shots(k, m)
        return [(k, single)] if single >= 1 else []
