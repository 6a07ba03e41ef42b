"""Monte Carlo's epsilon mode: a pilot, then fresh final stages.  Its exact coverage comes from
the dynamic program in benchmarks/mc_coverage.py; the estimator's runs are checked against that
program's distribution of calls, so the program models this estimator and not another."""
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import beta

from qrmc.run.estimators import Budget, ExactSampler, make_estimator
from qrmc.run.estimators.intervals import clopper_pearson
from qrmc.run.estimators.montecarlo import shots_for_half_width

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
from mc_coverage import fixed_coverage, sequential_coverage, staged_coverage  # noqa: E402

pytestmark = pytest.mark.filterwarnings("error")


def scipy_half_width(ones, shots, alpha):
    """Independent model: Clopper–Pearson from scipy.stats.beta."""
    low = 0.0 if ones == 0 else beta.ppf(alpha / 2, ones, shots - ones + 1)
    high = 1.0 if ones == shots else beta.ppf(1 - alpha / 2, ones + 1, shots - ones)
    return (high - low) / 2


@pytest.mark.parametrize("p, epsilon", [(0.5, 0.1), (0.5, 0.01), (0.1, 0.01), (0.003, 0.001), (0.97, 0.02)])
def test_shots_for_half_width_is_narrow_enough_and_not_much_more(p, epsilon):
    def widest(n):  # of the counts nearest n·p, as the sizing rule asks
        return max(scipy_half_width(min(max(ones, 0), n), n, 0.05) for ones in range(round(n * p) - 1, round(n * p) + 2))

    n = shots_for_half_width(clopper_pearson, p, epsilon, 0.05)
    assert widest(n) <= epsilon
    assert widest(int(n / 1.05)) > epsilon


@pytest.mark.parametrize("a, epsilon", [(0.5, 0.1), (0.1, 0.01), (0.3, 0.1), (0.5, 0.01), (0.01, 0.01), (1e-4, 0.1)])
def test_epsilon_mode_covers_at_least_95_percent_exactly(a, epsilon):
    staged = staged_coverage(a, epsilon, 0.05)
    assert staged["lower"] >= 0.95 and staged["unstopped"] < 1e-12


def test_the_old_doubling_design_under_covered():
    # Stopping on the interval of all shots so far: 0.941 at a = 1/2, epsilon 0.1 and 0.943 at
    # a = 0.1, epsilon 0.01 (exact), which the staged design fixes (above).
    assert sequential_coverage(0.5, 0.1, 0.05)["coverage"] < 0.945
    assert sequential_coverage(0.1, 0.01, 0.05)["coverage"] < 0.945


@pytest.mark.parametrize("a, epsilon", [(0.5, 0.1), (0.1, 0.01), (0.01, 0.01)])
def test_the_estimator_is_the_design_the_program_computes(a, epsilon):
    runs = [make_estimator("mc").estimate(ExactSampler(a, np.random.SeedSequence([s, 11])), Budget(epsilon=epsilon))
            for s in range(400)]
    calls = np.array([r.oracle_calls for r in runs], dtype=float)
    model = staged_coverage(a, epsilon, 0.05)
    # The mean calls of 400 runs within 4 standard errors of the program's (the old design's
    # mean differs: 194 against 130 at a = 1/2, epsilon 0.1).
    assert abs(calls.mean() - model["mean_calls"]) <= 4 * calls.std() / math.sqrt(calls.size) + 1
    assert all(r.half_width <= epsilon for r in runs)
    assert np.mean([r.ci_low <= a <= r.ci_high for r in runs]) >= 0.93


def test_budget_mode_is_one_clopper_pearson_interval():
    est = make_estimator("mc").estimate(ExactSampler(0.3, np.random.SeedSequence(5)), Budget(max_oracle_calls=777))
    (k, shots, ones), = est.records
    assert (k, shots) == (0, 777) and est.value == ones / 777
    low = beta.ppf(0.025, ones, shots - ones + 1)
    high = beta.ppf(0.975, ones + 1, shots - ones)
    assert (est.ci_low, est.ci_high) == pytest.approx((low, high), rel=1e-9)
    assert fixed_coverage(0.3, 777, 0.05) >= 0.95


def test_a_budget_too_small_for_epsilon_runs_as_the_budget_alone():
    # Not a pilot thrown away and a final stage of a few shots (a one-shot value of 1.0 at a = 1/2,
    # epsilon 0.1, 27 calls, before the review).
    for calls in (27, 101, 5000):
        for a in (0.5, 0.01):
            both = make_estimator("mc").estimate(ExactSampler(a, np.random.SeedSequence(1)),
                                                 Budget(epsilon=0.01, max_oracle_calls=calls))
            alone = make_estimator("mc").estimate(ExactSampler(a, np.random.SeedSequence(1)),
                                                  Budget(max_oracle_calls=calls))
            assert both == alone and both.oracle_calls == calls
    enough = make_estimator("mc").estimate(ExactSampler(0.5, np.random.SeedSequence(1)), Budget(epsilon=0.1))
    assert enough.notes == () and len(enough.records) == 2  # the pilot, then the final stage


class Scripted:
    """Ones for the pilot's shots, then half of every later stage's: a final stage that lands
    nearer 1/2 than the pilot said, so another, stricter stage is needed."""

    def __init__(self):
        self.calls = 0

    def sample(self, k, shots):
        self.calls += 1
        return 0 if self.calls == 1 else shots // 2


def test_a_budget_that_cuts_the_last_stage_short_says_so():
    worst = shots_for_half_width(clopper_pearson, 0.5, 0.1, 0.05 * 0.99)
    budget = Budget(epsilon=0.1, max_oracle_calls=26 + worst)
    est = make_estimator("mc").estimate(Scripted(), budget)
    assert est.oracle_calls <= budget.max_oracle_calls and len(est.records) == 3
    assert any("cut the last stage" in note for note in est.notes)
    # Without the budget the third stage runs whole, at 1% of the miss rate, and is narrow enough.
    free = make_estimator("mc").estimate(Scripted(), Budget(epsilon=0.1))
    assert free.notes == () and free.half_width <= 0.1 and len(free.records) == 3


@pytest.mark.slow  # 22 s here: epsilon 0.001 needs a million shots at a = 1/2
@pytest.mark.parametrize("epsilon", [0.1, 0.01, 0.001])
def test_epsilon_mode_covers_exactly_on_the_whole_grid(epsilon):
    for a in (1e-4, 0.01, 0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 1 - 1e-4):
        assert staged_coverage(a, epsilon, 0.05)["lower"] >= 0.95, a
