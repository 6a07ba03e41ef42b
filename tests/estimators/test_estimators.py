import math

import numpy as np
import pytest

from qrmc.run.estimators import ESTIMATORS, Budget, ExactSampler, MonteCarlo, make_estimator
from qrmc.run.estimators.fae import pick_shift
from qrmc.run.estimators.iqae import find_next_k

pytestmark = pytest.mark.filterwarnings("error")

NAMES = sorted(ESTIMATORS)
QUANTUM = ["fae", "iqae", "mlae"]


def run(name, a, seed, **budget):
    return make_estimator(name).estimate(ExactSampler(a, np.random.SeedSequence(seed)), Budget(**budget))


class ConstantSampler:
    """Deterministic device: always `fraction` of the shots read one (a = 0 or a = 1)."""

    def __init__(self, fraction):
        self.fraction = fraction

    def sample(self, k, shots):
        return shots * self.fraction


@pytest.mark.parametrize("name", NAMES)
def test_seeded_runs_are_reproducible(name):
    first = run(name, 0.3, 5, max_oracle_calls=3000)
    second = run(name, 0.3, 5, max_oracle_calls=3000)
    assert first == second
    assert run(name, 0.3, 6, max_oracle_calls=3000).records != first.records


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("calls", [1, 2, 7, 50, 999, 5000])
def test_budget_never_exceeded_and_calls_add_up(name, calls):
    for seed in range(3):
        est = run(name, 0.3, seed, max_oracle_calls=calls)
        recomputed = sum(shots * (2 * k + 1) for k, shots, *_ in est.records)
        assert est.oracle_calls == recomputed <= calls
        assert len(est.records) >= 1 and all(0 <= ones <= shots for _, shots, ones, *_ in est.records)
        assert est.estimator == name and est.confidence == 0.95


@pytest.mark.parametrize("name", NAMES)
def test_budget_mostly_spent(name):
    # Stopping early would waste the budget; every estimator should use most of it.
    est = run(name, 0.3, 1, max_oracle_calls=20_000)
    assert est.oracle_calls >= 0.8 * 20_000


@pytest.mark.parametrize("name", NAMES)
def test_interval_covers_truth_at_stated_rate(name):
    a, seeds = 0.3, 100
    hits = sum(
        est.ci_low <= a <= est.ci_high
        for est in (run(name, a, 1000 + s, max_oracle_calls=2000) for s in range(seeds))
    )
    assert hits >= 90  # 95% intervals; 90 of 100 leaves room for binomial noise


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("a", [0.0, 1.0, 1e-7, 1 - 1e-7, 1e-4, 1 - 1e-4, 0.5])
def test_edge_amplitudes(name, a):
    for seed in range(5):
        est = run(name, a, seed, max_oracle_calls=4000)
        values = (est.value, est.ci_low, est.ci_high)
        assert all(math.isfinite(v) for v in values)
        assert 0.0 <= est.ci_low <= est.value <= est.ci_high <= 1.0
        # ~6 standard errors at this budget: Monte Carlo 0.5/sqrt(4000), quantum ~C/4000.
        bound = 0.05 if name == "mc" else 5e-3
        assert abs(est.value - a) <= bound
        # The interval holds the truth, or misses it by less than its own width.
        assert max(est.ci_low - a, a - est.ci_high) <= est.ci_high - est.ci_low


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("calls", [1, 10, 3000])
def test_deterministic_device_gives_exact_answers(name, calls):
    est = make_estimator(name).estimate(ConstantSampler(0), Budget(max_oracle_calls=calls))
    assert est.value == 0.0 and est.ci_low == 0.0 and est.ci_high < 1.0
    assert all(ones == 0 for _, _, ones in est.records)
    est = make_estimator(name).estimate(ConstantSampler(1), Budget(max_oracle_calls=calls))
    assert est.value == 1.0 and est.ci_high == 1.0 and est.ci_low > 0.0


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("a", [0.3, 0.02])
def test_epsilon_budget_reaches_target(name, a):
    eps = 5e-3
    est = run(name, a, 3, epsilon=eps)
    assert (est.ci_high - est.ci_low) / 2 <= eps
    capped = run(name, a, 3, epsilon=1e-6, max_oracle_calls=4000)
    assert capped.oracle_calls <= 4000


@pytest.mark.parametrize("name", NAMES)
def test_error_shrinks_with_budget(name):
    a, seeds = 0.3, 30

    def rmse(calls):
        errors = [run(name, a, 500 + s, max_oracle_calls=calls).value - a for s in range(seeds)]
        return math.sqrt(np.mean(np.square(errors)))

    small, large = rmse(1000), rmse(10_000)
    # Ideal ratios are 10 (quantum, N^-1) and 3.2 (Monte Carlo, N^-1/2).
    assert large < (small / 4 if name in QUANTUM else small / 2)


def test_monte_carlo_estimate_is_the_sample_mean():
    # Under a budget, of all shots; in epsilon mode, of the final stage's fresh shots (the pilot's
    # only size it: tests/estimators/test_montecarlo.py).
    for budget in (Budget(max_oracle_calls=777), Budget(epsilon=0.02)):
        est = MonteCarlo().estimate(ExactSampler(0.3, np.random.SeedSequence(2)), budget)
        assert all(k == 0 for k, _, _ in est.records)
        _, shots, ones = est.records[-1]
        assert est.value == ones / shots
        assert len(est.records) == (1 if budget.epsilon is None else 2)


def test_monte_carlo_wilson_interval_option():
    est = MonteCarlo(interval="wilson").estimate(ConstantSampler(0), Budget(max_oracle_calls=100))
    assert est.ci_low == 0.0 and 0.0 < est.ci_high < 0.1
    with pytest.raises(ValueError):
        MonteCarlo(interval="bogus")


def test_quantum_estimators_use_grover_powers():
    for name in QUANTUM:
        est = run(name, 0.3, 0, max_oracle_calls=20_000)
        assert max(k for k, _, _ in est.records) >= 64


def test_find_next_k_keeps_interval_in_one_branch():
    # t in [0.30, 0.31]: n·t must not cross an integer; n <= 1/width = 100.
    k = find_next_k(0, 0.30, 0.31, 2.0, n_cap=math.inf)
    n = 2 * k + 1
    assert 2 <= n <= 100
    assert math.floor(n * 0.30) == math.floor(n * 0.31) or n * 0.31 == math.floor(n * 0.31)
    assert find_next_k(5, 0.0, 1.0, 2.0, n_cap=math.inf) == 5  # nothing wider fits


def test_pick_shift_separates_mirror_aliases_at_a_half():
    # t = 1/2 sits mid-branch for every n, so sin 4dθ ≈ 0 for all small d; the mirror
    # aliases one branch aside are told apart only by a partner with 2πd/n far from 0.
    k = 64
    n = 2 * k + 1
    d = pick_shift(k, 0.5 - 0.8 / n, 0.5 + 0.8 / n)
    assert 0.2 < d / n < 0.8, d


@pytest.mark.slow  # the default suite keeps the cheaper coverage checks of this estimator
def test_fae_has_no_alias_tail_at_a_half():
    # Every circuit reads 1 with probability 1/2 here: coin-flip data, the worst case
    # for aliases.  Before the fix single runs missed by 100-460 σ/N.
    a, budget, worst, covered = 0.5, 10_000, 0.0, 0
    for seed in range(200):
        est = make_estimator("fae").estimate(ExactSampler(a, np.random.SeedSequence([seed, budget])),
                                             Budget(max_oracle_calls=budget))
        worst = max(worst, abs(est.value - a) * est.oracle_calls / math.sqrt(a * (1 - a)))
        covered += est.ci_low <= a <= est.ci_high
    assert worst < 50 and covered >= 0.9 * 200, (worst, covered)


def test_pick_shift_avoids_multiples_of_pi():
    # t near 0.3: 4θ = 2π·0.3·d; d = 1 gives |sin(0.6π)| = 0.95.
    assert pick_shift(4, 0.299, 0.301) == 1
    # t near 1/2: 4dθ ≈ dπ for small d, so a good shift needs d near 1/(8·0.0011).
    d = pick_shift(300, 0.5 + 1e-3, 0.5 + 1.2e-3)
    assert d > 50 and abs(math.sin(2 * math.pi * d * (0.5 + 1.1e-3))) > 0.9
