"""Coverage, calibration and alias tails of the estimators (fixed seeds), and the grid
posterior against a brute-force one; the full sweep is under -m slow."""
import math

import numpy as np
import pytest

from qrmc.run.estimators import DEFAULT_ESTIMATOR, Budget, ExactSampler, make_estimator
from qrmc.run.estimators.posterior import SMALL_BUDGET, GridPosterior
from support.dense_posterior import dense_posterior

pytestmark = pytest.mark.filterwarnings("error")


def sweep(name, a, seeds, salt=0, **budget):
    """(coverage, C, worst |error|·N/σ, mean half-width / RMSE, mean N, runs with notes)."""
    est = make_estimator(name)
    runs = [est.estimate(ExactSampler(a, np.random.SeedSequence([s, salt])), Budget(**budget))
            for s in range(seeds)]
    errors = np.array([r.value - a for r in runs])
    calls = float(np.mean([r.oracle_calls for r in runs]))
    rmse = float(np.sqrt(np.mean(errors ** 2)))
    sigma = math.sqrt(a * (1 - a))
    coverage = float(np.mean([r.ci_low <= a <= r.ci_high for r in runs]))
    return (coverage, rmse * calls / sigma, float(np.abs(errors).max()) * calls / sigma,
            float(np.mean([r.half_width for r in runs])) / rmse, calls, sum(bool(r.notes) for r in runs))


def brute_posterior(records, points=400_001):
    """Independent model: uniform prior in θ, scipy binomial pmf on a dense grid."""
    _, w, a = dense_posterior(records, points)
    order = np.argsort(w)[::-1]
    keep = order[: np.searchsorted(np.cumsum(w[order]), 0.95) + 1]
    return float(w @ a), float(a[keep].min()), float(a[keep].max())


@pytest.mark.parametrize("records", [
    [(0, 10, 3), (1, 5, 4), (3, 4, 1)],
    [(0, 20, 11), (2, 8, 2), (5, 6, 5), (11, 4, 1), (23, 4, 3)],
    [(0, 8, 0), (4, 8, 0), (40, 4, 0)],            # a = 0: the interval starts at 0
])
def test_grid_posterior_matches_brute_force(records):
    mean, low, high = brute_posterior(records)
    post = GridPosterior.from_records(records)
    got_low, got_high = post.hpd(0.95)
    width = high - low
    assert post.mean() == pytest.approx(mean, abs=0.01 * width + 1e-9)
    assert got_low == pytest.approx(low, abs=0.01 * width + 1e-9)
    assert got_high == pytest.approx(high, abs=0.01 * width + 1e-9)


def test_grid_posterior_resolves_fine_circuits_of_fixed_schedules():
    # One circuit with n = 4001 ones at p = sin²(4001θ): the brute force needs every
    # branch; a coarse 1024-point grid would alias.
    records = [(0, 30, 9), (1, 30, 20), (4, 10, 7), (16, 10, 2), (64, 10, 8), (256, 10, 6), (2000, 10, 4)]
    mean, low, high = brute_posterior(records, points=2_000_001)
    got_low, got_high = GridPosterior.from_records(records).hpd(0.95)
    assert got_low == pytest.approx(low, abs=0.02 * (high - low))
    assert got_high == pytest.approx(high, abs=0.02 * (high - low))


def test_default_estimator_is_the_one_the_cli_and_runner_use():
    from qrmc.cli import cli
    from qrmc.run.runner import RunSettings

    for command in ("run", "render"):
        option = next(p for p in cli.commands[command].params if p.name == "estimator")
        assert option.default == DEFAULT_ESTIMATOR
    assert RunSettings().estimator == DEFAULT_ESTIMATOR


@pytest.mark.parametrize("a, calls", [(0.05, 1000), (0.3, 10_000)])
def test_bae_is_sound_calibrated_and_efficient(a, calls):
    # iqae, an earlier default, gave C 11-12 here (docs/estimators.md).
    coverage, c, worst, calibration, _, _ = sweep("bae", a, 100, salt=calls, max_oracle_calls=calls)
    assert coverage >= 0.9          # 95% nominal; 100 runs leave ~2 standard errors
    assert worst <= 20              # no alias tail
    # Half-width tracks the error: bae reports the 97.5% HPD (z = 2.24 for Gaussian
    # errors; the 95% one under-covered near the edges), measured 2.61 here (2.27 before).
    assert 1.4 <= calibration <= 2.7
    assert c <= 6.0


def test_chebae_has_no_alias_tail_at_a_half_where_bae_has():
    # bae errs by 32 σ/N on seed 85 of these (113 σ/N worst over 1,000 seeds, chebae 44);
    # the 1,000-seed sweeps of both are in docs/estimators.md.
    coverage, c, worst, calibration, _, _ = sweep("chebae", 0.5, 100, salt=20261216, max_oracle_calls=1000)
    assert coverage >= 0.9 and 1.4 <= calibration <= 2.7
    assert worst <= 20 and c <= 6.0
    bae = make_estimator("bae").estimate(ExactSampler(0.5, np.random.SeedSequence([85, 20261216])),
                                         Budget(max_oracle_calls=1000))
    assert abs(bae.value - 0.5) * bae.oracle_calls / 0.5 > 30


def test_default_estimator_covers_near_the_edge():
    # The posterior's own 95% HPD covered 0.927 of these 300 runs at a = 1e-4 (the level
    # is an average over the prior, not a promise at each a); bae and chebae report the
    # HPD at half the miss rate (bae's covers 0.957 of them).
    coverage, _, _, calibration, _, _ = sweep(DEFAULT_ESTIMATOR, 1e-4, 300, salt=20261216, max_oracle_calls=1000)
    assert coverage >= 0.945
    assert calibration <= 2.6


def test_bae_check_rounds_pull_back_a_far_mode():
    # Seed 774 is bae's worst of 1,000 at a = 0.01, 10⁴ calls: it ends at 0.018, 810 σ/N
    # off (inside its wide interval).  chebae's check rounds, as an option of bae, bring it
    # back; they are not bae's default (sixth pass: C 6.07 -> 7.44 at a = 1e-4, 10³ calls).
    def error(**opts):
        r = make_estimator("bae", **opts).estimate(ExactSampler(0.01, np.random.SeedSequence([774, 20261216])),
                                                   Budget(max_oracle_calls=10_000))
        return abs(r.value - 0.01) * r.oracle_calls / math.sqrt(0.01 * 0.99)
    assert error() > 500
    assert error(check=1e-4) < 20


def test_bae_at_a_half_is_sound_but_short_of_the_efficiency_goal():
    # Every circuit is a coin flip at a = 1/2.  Measured (100 seeds): coverage 0.95,
    # C 7.1, worst 32 σ/N — sound and calibrated, but the C <= 5 / 20 σ/N goal is missed.
    coverage, c, worst, calibration, _, _ = sweep("bae", 0.5, 100, salt=1000, max_oracle_calls=1000)
    assert coverage >= 0.9 and 1.4 <= calibration <= 2.6
    assert c <= 8.0 and worst <= 40


@pytest.mark.slow  # the default suite keeps the cheaper coverage checks of this estimator
def test_iqae_interval_is_calibrated_not_4_sigma():
    # The union-bound window is ≈ ±4.7 RMSE wide; the posterior inside it is not.
    window = make_estimator("iqae", interval="window")
    calibrated = sweep("iqae", 0.3, 80, max_oracle_calls=10_000)
    runs = [window.estimate(ExactSampler(0.3, np.random.SeedSequence([s, 0])), Budget(max_oracle_calls=10_000))
            for s in range(80)]
    window_ratio = np.mean([r.half_width for r in runs]) / math.sqrt(np.mean([(r.value - 0.3) ** 2 for r in runs]))
    assert window_ratio > 3.5
    assert calibrated[3] <= 2.6 and calibrated[0] >= 0.88


def test_iqae_epsilon_mode_stops_earlier_with_calibrated_interval():
    def calls(**opts):
        est = make_estimator("iqae", **opts)
        return np.mean([est.estimate(ExactSampler(0.3, np.random.SeedSequence(s)), Budget(epsilon=1e-3)).oracle_calls
                        for s in range(10)])
    assert calls() < 0.8 * calls(interval="window")


def test_mlae_epsilon_mode_covers_at_a_half():
    # Running ever finer levels past the plan, 17% of these runs ended with the truth outside
    # their interval (coverage 0.827, a mean 670 calls; 0.835 over 1,000 seeds): every circuit is a coin
    # flip at a = 1/2, and finer levels only add aliases.  Repeating the planned levels
    # removes them.
    coverage, _, _, _, calls, _ = sweep("mlae", 0.5, 300, salt=20261216, epsilon=0.1)
    assert coverage >= 0.95 and calls < 200


def test_mlae_reports_the_hpd_at_half_the_miss_rate():
    # The posterior's own 95% HPD covered 0.937 of these runs (a = 1/2, 10³ calls); the
    # 97.5% one, mlae's default since the sixth pass, 0.963.
    assert sweep("mlae", 0.5, 300, salt=20261216, max_oracle_calls=1000)[0] >= 0.95
    est = make_estimator("mlae", miss_factor=1.0)
    runs = [est.estimate(ExactSampler(0.5, np.random.SeedSequence([s, 20261216])), Budget(max_oracle_calls=1000))
            for s in range(300)]
    assert np.mean([r.ci_low <= 0.5 <= r.ci_high for r in runs]) < 0.95


def test_mlae_epsilon_mode_repeats_its_plan():
    est = make_estimator("mlae")
    budget = Budget(epsilon=0.1)
    runs = [est.estimate(ExactSampler(0.5, np.random.SeedSequence([s, 20261216])), budget) for s in range(40)]
    last, by_epsilon = est.last_level(budget, 1.959963984540054)
    assert by_epsilon
    plan = est.plan(last)
    long = [r for r in runs if len(r.records) > len(plan)]
    assert long  # at a = 1/2 the plan alone often leaves an alias
    for r in long:
        assert [(k, m) for k, m, _ in r.records] == (plan * 100)[:len(r.records)]


def test_mlae_with_an_epsilon_the_budget_cannot_reach_runs_as_under_the_budget_alone():
    # The budget sets the plan there, so its leftover calls go to the next levels, as without epsilon.
    est = make_estimator("mlae")
    for s in range(10):
        runs = [est.estimate(ExactSampler(0.3, np.random.SeedSequence([s, 9])), Budget(**b))
                for b in ({"max_oracle_calls": 10_000}, {"max_oracle_calls": 10_000, "epsilon": 1e-5})]
        assert runs[0].records == runs[1].records and runs[0].value == runs[1].value


def test_mlae_likelihood_ratio_option_reports_the_likelihood_ratio_region():
    from qrmc.run.estimators.angles import amplitude_from_angle
    from qrmc.run.estimators.likelihood import likelihood_region

    est = make_estimator("mlae", interval="likelihood-ratio")
    for budget in (Budget(max_oracle_calls=2000), Budget(epsilon=0.01)):
        r = est.estimate(ExactSampler(0.3, np.random.SeedSequence(5)), budget)
        assert r.oracle_calls >= SMALL_BUDGET
        _, low, high = likelihood_region(r.records, 0.0, 1.0, 1.959963984540054 ** 2 / 2)
        assert (r.ci_low, r.ci_high) == pytest.approx((amplitude_from_angle(low), amplitude_from_angle(high)))


def test_mlae_epsilon_mode_stops_after_max_levels_and_says_so(monkeypatch):
    # The plan repeats until the interval is narrow enough; a device whose counts keep it wide
    # must not keep a run going for ever.
    from qrmc.run.estimators import mlae

    monkeypatch.setattr(mlae, "MAX_LEVELS", 5)
    r = make_estimator("mlae").estimate(ExactSampler(0.3, np.random.SeedSequence(1)), Budget(epsilon=1e-4))
    assert len(r.records) == 5 and r.half_width > 1e-4
    assert any("stopped after 5 levels without reaching epsilon" in n for n in r.notes)


@pytest.mark.slow
def test_mlae_epsilon_mode_covers_at_a_half_small_epsilon():
    # 0.943 of these 300 runs before the sixth pass, 0.973 after (the likelihood-ratio
    # interval: 0.83).
    coverage = sweep("mlae", 0.5, 300, salt=1, epsilon=0.01)[0]
    assert coverage >= 0.95


@pytest.mark.parametrize("name", ["mlae", "fae", "chebae"])
def test_small_budgets_say_so_and_widen(name):
    coverage, _, _, _, calls, noted = sweep(name, 0.5, 150, salt=2, max_oracle_calls=100)
    assert calls < SMALL_BUDGET and noted == 150
    assert coverage >= 0.93
    big = make_estimator(name).estimate(ExactSampler(0.5, 1), Budget(max_oracle_calls=5000))
    assert big.notes == ()


# --------------------------------------------------------------------------- slow sweep
SWEEP_A = [1e-4, 0.01, 0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 1 - 1e-4]


@pytest.mark.slow
@pytest.mark.parametrize("name", ["chebae", "bae", "iqae", "mlae", "fae"])
@pytest.mark.parametrize("a", [0.0, *SWEEP_A, 1.0])
@pytest.mark.parametrize("budget", [{"max_oracle_calls": 100}, {"max_oracle_calls": 1000},
                                    {"max_oracle_calls": 10_000}, {"epsilon": 0.01}, {"epsilon": 0.001}])
def test_sweep_coverage(name, a, budget):
    seeds = 300
    est = make_estimator(name)
    runs = [est.estimate(ExactSampler(a, np.random.SeedSequence([s, 3])), Budget(**budget)) for s in range(seeds)]
    coverage = np.mean([r.ci_low <= a <= r.ci_high for r in runs])
    assert coverage >= 0.95 - 3 * math.sqrt(0.95 * 0.05 / seeds)


# The issue's goal, worst ≤ 20 σ/N over 1,000 seeds (300 at 10⁵), fails with the eleventh pass' design
# (docs/estimators.md) at three points, all at the edges: a = 10⁻⁴ with 10³ calls (20.4, two runs),
# 1 − 10⁻⁴ with 10³ (20.3) and 10⁴ calls (27.2, seed 847).  (The tenth pass: a = 10⁻⁴ 21.0, 1/2 79.1
# and 1 − 10⁻⁴ 21.1, all with 10³ calls; the ninth beyond 25 σ/N at five points of 10⁴ and 10⁵.)
LONG_TAIL = {(1e-4, 1000): "two runs end 20.4 σ/N off", (1 - 1e-4, 1000): "a run ends 20.3 σ/N off",
             (1 - 1e-4, 10_000): "a run ends 27.2 σ/N off"}


def sweep_points():
    return [pytest.param(a, calls, marks=pytest.mark.xfail(strict=True, reason=LONG_TAIL[a, calls]))
            if (a, calls) in LONG_TAIL else (a, calls) for calls in (1000, 10_000, 100_000) for a in SWEEP_A]


@pytest.mark.slow
@pytest.mark.parametrize("a", SWEEP_A)
@pytest.mark.parametrize("calls", [1000, 10_000, 100_000])
def test_sweep_default_sound(a, calls):
    # The sweep for the default estimator: 1,000 seeds (100 at 10⁵ calls).
    seeds = 1000 if calls < 100_000 else 100
    coverage = sweep(DEFAULT_ESTIMATOR, a, seeds, salt=20261216, max_oracle_calls=calls)[0]
    assert coverage >= 0.95 - 3 * math.sqrt(0.95 * 0.05 / seeds)


@pytest.mark.slow
@pytest.mark.parametrize("a,calls", sweep_points())
def test_sweep_default_calibrated(a, calls):
    # 300 seeds at 10⁵ (as the sweep): on 100, hw/RMSE at a = 0.3 read 2.72, the RMSE of 100 runs
    # being itself uncertain by ~7%; on 300 it is 2.35.
    seeds = 1000 if calls < 100_000 else 300
    _, c, worst, calibration, _, _ = sweep(DEFAULT_ESTIMATOR, a, seeds, salt=20261216, max_oracle_calls=calls)
    # The eleventh pass (docs/estimators.md), 1,000 seeds at 10³ and 10⁴ calls: hw/RMSE
    # 2.13-2.33, C 4.14-4.71, worst 12.5-16.8 σ/N but for LONG_TAIL; the third pass' alias runs
    # (462 σ/N, C 15.9) fail this.  At 10⁵ calls (300 seeds): hw/RMSE 2.08-2.29, C 4.11-4.60,
    # worst 11.8-15.1.  The bound is the goal (25 until the ninth pass).
    assert 1.4 <= calibration <= 2.7 and c <= 6.0 and worst <= 20
