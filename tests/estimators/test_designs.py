"""bae's design helpers, the Chebyshev-AE-style estimator and the widened IQAE/FAE
intervals, each against an independent model (enumeration, a dense scipy posterior)."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.stats import binom, entropy

from qrmc.run.estimators import Budget, ExactSampler, make_estimator
from qrmc.run.estimators.angles import angle_from_amplitude
from qrmc.run.estimators.angles import largest_fitting_n
from qrmc.run.estimators.chebyshev import check_circuit, largest_holding_n, near_hull, startup_circuit
from qrmc.run.estimators.posterior import GridPosterior
from support.dense_posterior import dense_posterior

# Earlier chebae designs, reached through options: the tenth pass (design 6: the 99% hull, check
# rounds at any n) and the ninth (design 5: without near rounds too).
TENTH = {"alias_risk": 1e-2, "check_hold": False}
NINTH = {"near": None, **TENTH}

pytestmark = pytest.mark.filterwarnings("error")


def dense_hpd(records, level, t_lo=0.0, t_hi=1.0, points=200_001):
    """Independent model: uniform prior in θ on [t_lo, t_hi]·π/2, scipy pmf, HPD hull in a."""
    theta = np.linspace(t_lo * math.pi / 2, t_hi * math.pi / 2, points)
    pooled = {}
    for k, m, h in records:
        pooled[k] = np.add(pooled.get(k, (0, 0)), (m, h))
    log = np.zeros(points)
    with np.errstate(divide="ignore"):
        for k, (m, h) in pooled.items():
            p = np.sin((2 * k + 1) * theta) ** 2
            # log pmf up to a constant; 0·log 0 = 0
            log += (h * np.log(p) if h else 0.0) + ((m - h) * np.log1p(-p) if m > h else 0.0)
    w = np.exp(log - log.max())
    w /= w.sum()
    a = np.sin(theta) ** 2
    order = np.argsort(w)[::-1]
    keep = order[: np.searchsorted(np.cumsum(w[order]), level) + 1]
    return float(a[keep].min()), float(a[keep].max())


def test_expected_variance_after_a_round_matches_enumeration():
    post = GridPosterior.from_records([(0, 4, 1), (1, 4, 3), (3, 4, 2)])
    ns = np.array([1.0, 3.0, 5.0, 11.0, 21.0])
    t, w, a = post.t, post.w, post.a
    for shots in (1, 4, 7, 600):  # 600: the bare likelihood times the coefficient underflowed
        brute = []
        for n in ns:
            p = np.sin(np.pi * n * t / 2) ** 2
            total = 0.0
            for h in range(shots + 1):  # the posterior after each outcome, weighted by its chance
                like = binom.pmf(h, shots, p)
                z = like @ w
                q = w * like / z
                total += z * (q @ (a * a) - (q @ a) ** 2)
            brute.append(total)
        assert post.expected_variance_shots(ns, shots) == pytest.approx(brute, rel=1e-9)


def test_hpd_in_t_is_the_hpd_in_a_mapped_back():
    post = GridPosterior.from_records([(0, 20, 11), (2, 8, 2), (5, 6, 5)])
    lo, hi = post.hpd_t(0.9)
    a_lo, a_hi = post.hpd(0.9)
    assert (angle_from_amplitude(a_lo), angle_from_amplitude(a_hi)) == pytest.approx((lo, hi), abs=1e-12)


def test_chebae_runs_the_largest_circuit_whose_branch_holds_the_interval():
    # The rule alone: no slack, no startup, check, reserve or diluted rounds between the steps.
    est = make_estimator("chebae", alias_risk=1e-3, slack=0.0, check=None, startup=0, dilute=False,
                         near=None).estimate(
        ExactSampler(0.3, 7), Budget(max_oracle_calls=1000))
    ns = [2 * k + 1 for k, _, _ in est.records]
    # Not tied to a growth ratio: some step grows n by less than 2 (IQAE's min_ratio).
    assert any(1 < b / a < 2 for a, b in zip(ns, ns[1:]))
    # Replay: before each circuit, the dense posterior's 99.9% hull lies in one branch of n,
    # and n + 2 (when affordable) would not fit.
    for i in range(4, len(ns) - 3, max(1, len(ns) // 6)):  # a few steps, to stay fast
        n, records = ns[i], est.records[:i]
        lo, hi = dense_hpd(records, 1 - 1e-3, points=50_001)
        t_lo, t_hi = angle_from_amplitude(lo), angle_from_amplitude(hi)
        assert math.floor(n * t_lo) + 1 >= n * t_hi - 2e-3 * n  # grid-level tolerance
        m = n + 2
        assert not math.floor(m * t_lo) + 1 >= m * t_hi + 2e-2 * m


def fits_brute(n, t_lo, t_hi, slack):
    """Independent model: some branch [b, b+1] of n, widened by slack, holds n·[t_lo, t_hi]."""
    return any(b - slack <= n * t_lo and n * t_hi <= b + 1 + slack
               for b in range(math.floor(n * t_lo) - 2, math.floor(n * t_lo) + 3))


@settings(max_examples=300, deadline=None)
@given(st.floats(0, 1), st.floats(1e-5, 0.6), st.integers(1, 5000), st.sampled_from([0.0, 0.05, 0.1, 0.3]))
def test_largest_fitting_n_is_the_largest_odd_n_whose_widened_branch_holds_the_hull(t_lo, width, cap, slack):
    t_hi = min(1.0, t_lo + width)
    n = largest_fitting_n(t_lo, t_hi, cap, slack, n_floor=1)
    assert n is not None and n % 2 == 1 and n <= max(cap, 1) and fits_brute(n, t_lo, t_hi, slack)
    assert not any(fits_brute(m, t_lo, t_hi, slack) for m in range(n + 2, cap + 1, 2))


@pytest.mark.parametrize("records, risk", [
    ([(0, 40, 20), (2, 10, 5), (6, 6, 3)], 1e-2),       # a = 1/2: hull off the branch centre
    ([(0, 30, 9), (1, 20, 14), (4, 8, 6)], 1e-2),       # no n >= 3 holds 99%
    ([(0, 60, 18), (1, 40, 28), (4, 20, 15), (9, 10, 2)], 1e-2),
    ([(0, 50, 1), (3, 10, 0), (8, 6, 1)], 5e-2),        # near a = 0
    ([(0, 30, 0), (2, 10, 0), (7, 4, 0)], 1e-2),        # a = 0: the mass piles at t = 0
])
def test_largest_holding_n_is_the_largest_odd_n_whose_branch_holds_the_mass(records, risk):
    # Independent model: the dense posterior's mass in the branch of n around its median.
    theta, w, _ = dense_posterior(records, 400_001)
    t = theta / (math.pi / 2)
    median = t[np.searchsorted(np.cumsum(w), 0.5)]

    def held(n):
        b = math.floor(n * median)
        return w[(t >= b / n) & (t <= (b + 1) / n)].sum()

    post = GridPosterior.from_records(records)
    n = largest_holding_n(post, risk, 10_000) or 1  # None: no n >= 3 holds it (chebae runs n = 1)
    lo, hi = post.hpd_t(1 - risk)
    assert n % 2 == 1 and held(n) >= 1 - risk - 2e-3
    assert not any(held(m) >= 1 - risk + 2e-3 for m in range(n + 2, int(1 / (hi - lo)) + 1, 2))
    # It is never below the hull rule's n: a hull inside a branch leaves at most risk outside.
    assert n >= (largest_fitting_n(lo, hi, 10_000) or 1)


def test_slack_lets_the_hull_overrun_the_branch_by_at_most_that_much():
    est = make_estimator("chebae", check=None, slack=0.1, startup=0, dilute=False).estimate(
        ExactSampler(0.5, 3), Budget(max_oracle_calls=3000))
    ns = [2 * k + 1 for k, _, _ in est.records]
    overran = 0
    for i in range(6, len(ns) - 3, max(1, len(ns) // 12)):
        n, records = ns[i], est.records[:i]
        lo, hi = dense_hpd(records, 1 - 1e-2, points=50_001)
        t_lo, t_hi = angle_from_amplitude(lo), angle_from_amplitude(hi)
        assert fits_brute(n, t_lo + 2e-3 / n, t_hi - 2e-3 / n, 0.1)   # grid-level tolerance
        overran += not fits_brute(n, t_lo, t_hi, 0.0)
    assert overran  # at a = 1/2 every branch is centred on the truth: the slack is used


def test_check_circuit_tells_the_far_mode_from_the_main_one_best_per_call():
    # Two modes: n = 1 says a ≈ 0.3, n = 7 is ambiguous between two branches.
    post = GridPosterior.from_records([(0, 40, 12), (3, 3, 3), (3, 2, 1)])
    lo, hi = post.hpd_t(0.6)
    mass, t_alt, _, t_main = post.far_mode(lo, hi, 0.5)
    assert 1e-3 < mass < 0.5 and not lo - 0.5 * (hi - lo) <= t_alt <= hi + 0.5 * (hi - lo)
    n = check_circuit(post, lo, hi, 41, threshold=1e-4, gap=0.5)

    def score(m):  # independent: scipy's relative entropy of the two Bernoulli laws
        p, q = (math.sin(math.pi * m * t / 2) ** 2 for t in (t_main, t_alt))
        return min(entropy([p, 1 - p], [q, 1 - q]), entropy([q, 1 - q], [p, 1 - p])) / m
    best = max(range(1, 42, 2), key=score)
    assert n == best and score(n) > 0
    assert check_circuit(post, lo, hi, 41, threshold=0.9, gap=0.5) is None


def _mass_score(post, lo, hi, m, gap=0.5):
    """Independent model of a mass check's score: −log of the far points' mass-weighted
    Bhattacharyya coefficient against the main mode's mean, per call, from sin²(mθ) in Python
    loops over every far point (check_circuit keeps the heaviest CHECK_POINTS)."""
    width = hi - lo
    far = [(t, w) for t, w in zip(post.t, post.w) if t < lo - gap * width or t > hi + gap * width]
    near = [(t, w) for t, w in zip(post.t, post.w) if lo - gap * width <= t <= hi + gap * width]
    theta_main = math.pi / 2 * sum(t * w for t, w in near) / sum(w for _, w in near)
    p = math.sin(m * theta_main) ** 2
    total = sum(w * (math.sqrt(p * math.sin(m * math.pi * t / 2) ** 2)
                     + math.sqrt((1 - p) * math.cos(m * math.pi * t / 2) ** 2)) for t, w in far)
    return -math.log(total / sum(w for _, w in far)) / m


def test_a_mass_check_weighs_all_the_far_mass_not_its_highest_point():
    # Seed 621 at a = 1/2, 10³ calls (the eighth pass' longest run, 47.3 σ/N), after 39 rounds:
    # 7e-3 of the mass lies right of the hull t ∈ [0.470, 0.545], spread over hundreds of points.
    # Allowed n up to 201, the check against its highest point (t = 0.603) takes n = 53, which
    # separates that one point and leaves the odds of the rest almost as they were.
    est = make_estimator("chebae", check_target="mode", **NINTH).estimate(
        ExactSampler(0.5, np.random.SeedSequence([621, 20261216])), Budget(max_oracle_calls=1000))
    post = GridPosterior.from_records(est.records[:39])
    lo, hi = post.hpd_t(0.99)
    assert post.far_points(lo, hi, 0.5).size > 512   # the truncation to the heaviest points is in play
    by_mode = check_circuit(post, lo, hi, 201, 1e-4, 0.5, 0.03)
    by_mass = check_circuit(post, lo, hi, 201, 1e-4, 0.5, 0.03, target="mass")
    scores = {m: _mass_score(post, lo, hi, m) for m in range(1, 202, 2)}
    best = max(scores, key=scores.get)
    assert scores[by_mass] >= 0.99 * scores[best]
    assert by_mode != by_mass and scores[by_mode] < 0.5 * scores[best]


@pytest.mark.parametrize("seed", [621, 287])
def test_chebae_mass_checks_end_the_eighth_pass_longest_runs_within_20(seed):
    # a = 1/2, 10³ calls: with check rounds against the highest far point these runs end 47.3 and
    # 34.7 σ/N off (the eighth pass' sweep); against all the far mass, within 20 σ/N, covered.
    # The two designs part at the first check round (seed 621: n = 3 against n = 5 at round 34), so
    # this pins two seeds; the tail itself is measured over 18,000 runs (docs/estimators.md).
    a, calls, sigma = 0.5, 1000, 0.5

    def run(**options):
        return make_estimator("chebae", **options).estimate(
            ExactSampler(a, np.random.SeedSequence([seed, 20261216])), Budget(max_oracle_calls=calls))

    bad = run(check_target="mode", **NINTH)
    assert abs(bad.value - a) * calls / sigma > 30
    good = run(**NINTH)
    assert good.ci_low <= a <= good.ci_high and abs(good.value - a) * calls / sigma <= 20


def _ninth_pass(a, calls, seed):
    return make_estimator("chebae", **NINTH).estimate(
        ExactSampler(a, np.random.SeedSequence([seed, 20261216])), Budget(max_oracle_calls=calls))


@pytest.mark.parametrize("rounds, low, high", [(83, True, False), (88, True, True)])
def test_near_hull_stretches_each_side_whose_tail_holds_the_mass(rounds, low, high):
    # Seed 469 at a = 1/2, 10⁴ calls, the ninth pass (no near rounds): the 81st circuit (n = 363,
    # the truth by its branch end) reads the outcome the truth makes unlikely and leaves the truth
    # just below the 99% hull.  After 83 circuits 3.0e-4 of the mass lies more than a quarter hull
    # width below it and 1.4e-5 above; after 88, 1.7e-4 on each side.
    records = _ninth_pass(0.5, 10_000, 469).records[:rounds]
    post = GridPosterior.from_records(records)
    lo, hi = post.hpd_t(0.99)
    width = hi - lo
    theta, w, _ = dense_posterior(records, 2_000_001)   # independent model of the same tails
    t = 2 * theta / math.pi
    below, above = w[t < lo - 0.25 * width].sum(), w[t > hi + 0.25 * width].sum()
    assert (below > 1.2e-4, above > 1.2e-4) == (low, high)   # away from the default threshold, 1e-4
    assert (below < 0.8e-4 or low) and (above < 0.8e-4 or high)
    stretched = near_hull(post, lo, hi, 1e-4, 0.25, 0.3)
    assert stretched == pytest.approx((lo - 0.3 * width if low else lo, hi + 0.3 * width if high else hi), abs=1e-15)
    # "shift" moves the whole hull when one side only holds the tail
    shifted = near_hull(post, lo, hi, 1e-4, 0.25, 0.3, "shift")
    assert shifted == (stretched if low and high else pytest.approx((lo - 0.3 * width, hi - 0.3 * width), abs=1e-15))
    assert near_hull(post, lo, hi, 0.5, 0.25, 0.3) == (lo, hi)   # no side holds half the mass


@pytest.mark.parametrize("a, calls, seed, before", [(0.5, 10_000, 469, 25.1), (0.5, 10_000, 318, 24.3),
                                                   (0.1, 1000, 191, 22.5)])
def test_near_rounds_end_the_ninth_pass_longest_runs_within_20(a, calls, seed, before):
    # One rare outcome late in the run leaves the truth a few tenths of a hull width outside the hull,
    # too near to be far mass for the check rounds; every later branch is fitted to the hull, so the
    # truth lies beyond its end and the data cannot tell it from its mirror inside.  Near rounds give
    # the branch the side where that tail lies.  (The tail itself: 18,000 runs, docs/estimators.md.)
    sigma = math.sqrt(a * (1 - a))
    bad = _ninth_pass(a, calls, seed)
    assert abs(bad.value - a) * calls / sigma == pytest.approx(before, abs=0.05)
    assert not bad.ci_low <= a <= bad.ci_high
    good = make_estimator("chebae", **TENTH).estimate(
        ExactSampler(a, np.random.SeedSequence([seed, 20261216])), Budget(max_oracle_calls=calls))
    assert good.ci_low <= a <= good.ci_high and abs(good.value - a) * calls / sigma <= 20


def test_a_held_check_round_keeps_every_branch_end_out_of_the_hull():
    # Seed 936 at a = 1/2, 10³ calls, the tenth pass: after 76 circuits the check round against
    # the far mass takes n = 19, whose branch end 10/19 lies inside the hull; held, it takes the
    # n <= 19 with one branch over the whole hull that tells the far mass apart best per call.
    records = make_estimator("chebae", **TENTH).estimate(
        ExactSampler(0.5, np.random.SeedSequence([936, 20261216])), Budget(max_oracle_calls=1000)).records[:76]
    post = GridPosterior.from_records(records)
    lo, hi = post.hpd_t(0.99)
    free = check_circuit(post, lo, hi, 19, 1e-4, 0.5, 0.03, target="mass")
    held = check_circuit(post, lo, hi, 19, 1e-4, 0.5, 0.03, target="mass", hold=(lo, hi))
    assert free == 19 and math.floor(19 * lo) != math.floor(19 * hi)
    holding = [m for m in range(1, 20, 2) if math.floor(m * lo) == math.floor(m * hi)]
    scores = {m: _mass_score(post, lo, hi, m) for m in holding}
    assert held in holding and scores[held] >= 0.99 * max(scores.values())
    assert 1 in holding and held != 1   # n = 1 holds any hull; a larger one tells more here


@pytest.mark.parametrize("seed, options, before, covered", [
    (936, TENTH, 79.1, False), (580, TENTH, 54.8, True), (847, TENTH, 32.3, False),
    # the 99.5% hull without held checks: a check round at n = 3 by the truth (a = 0.7)
    (705, {"check_hold": False}, 28.75, False)])
def test_design_7_ends_the_tenth_pass_longest_runs_within_20(seed, options, before, covered):
    # a = 1/2, 10³ calls: the tenth pass' three runs beyond 20 σ/N (the sweep in docs/estimators.md);
    # each part of design 7 alone leaves one of these seeds long (seed 705 above, 847 with held
    # checks at the 99% hull).  The tail itself is measured over 18,000 runs.
    a = 0.7 if seed == 705 else 0.5
    sigma, calls = math.sqrt(a * (1 - a)), 1000

    def run(**opts):
        return make_estimator("chebae", **opts).estimate(
            ExactSampler(a, np.random.SeedSequence([seed, 20261216])), Budget(max_oracle_calls=calls))

    bad = run(**options)
    assert abs(bad.value - a) * calls / sigma == pytest.approx(before, abs=0.05)
    assert (bad.ci_low <= a <= bad.ci_high) == covered
    good = run()
    assert good.ci_low <= a <= good.ci_high and abs(good.value - a) * calls / sigma <= 20


def test_design_7_ends_the_tenth_pass_confidently_wrong_epsilon_run_covered():
    # The tenth pass' epsilon grid: a = 1/2, epsilon 0.001, seed 847 stopped after 5,467 calls
    # 119 σ/N off (at its own calls) with an interval that excludes the truth and no note.
    a, budget = 0.5, Budget(epsilon=0.001)

    def run(**opts):
        return make_estimator("chebae", **opts).estimate(ExactSampler(a, np.random.SeedSequence([847, 20261216])),
                                                          budget)

    bad = run(**TENTH)
    assert abs(bad.value - a) * bad.oracle_calls / 0.5 == pytest.approx(119.0, abs=0.05)
    assert not bad.ci_low <= a <= bad.ci_high and not bad.notes
    good = run()
    assert good.ci_low <= a <= good.ci_high and abs(good.value - a) * good.oracle_calls / 0.5 <= 20
    assert good.ci_high - good.ci_low <= 2 * 0.001


@pytest.mark.parametrize("a,calls", [(0.01, 100), (0.5, 1000)])
def test_mass_past_startup_tests_the_highest_point_while_n_is_small(monkeypatch, a, calls):
    # Every check round of the variant asks for the mass target exactly when the round's n is
    # above startup, and its records are those of a run whose check rounds were so chosen by hand.
    from qrmc.run.estimators import chebyshev

    asked, real = [], chebyshev.check_circuit

    def spy(post, lo, hi, n_top, threshold, gap, share, target, hold=None):
        asked.append((n_top, target))
        return real(post, lo, hi, n_top, threshold, gap, share, target, hold)

    def by_hand(post, lo, hi, n_top, threshold, gap, share, target, hold=None):
        return real(post, lo, hi, n_top, threshold, gap, share, "mass" if n_top > 15 else "mode", hold)

    def run(patch, **options):
        monkeypatch.setattr(chebyshev, "check_circuit", patch)
        return make_estimator("chebae", **options).estimate(
            ExactSampler(a, np.random.SeedSequence([3, 20261216])), Budget(max_oracle_calls=calls))

    variant = run(spy, check_target="mass-past-startup")
    targets = {target for _, target in asked}
    assert targets == ({"mode"} if calls < 1000 else {"mode", "mass"})
    assert all((target == "mass") == (n_top > 15) for n_top, target in asked)
    assert run(by_hand).records == variant.records


def dense_gain(records, ns, shots=1, points=100_001):
    """Independent model: log(Var[a] / E[Var[a] after `shots` shots at n]) / n on a dense θ grid."""
    theta, w, a = dense_posterior(records, points)
    var = w @ a**2 - (w @ a) ** 2
    gains = []
    for n in ns:
        after = 0.0
        for h in range(shots + 1):  # every outcome of the round, by its chance
            like = binom.pmf(h, shots, np.sin(n * theta) ** 2)
            z = w @ like
            q = w * like / z
            after += z * (q @ a**2 - (q @ a) ** 2)
        gains.append(math.log(var / after) / n)
    return np.array(gains)


@settings(max_examples=40, deadline=None)
@given(st.floats(0.02, 0.98), st.lists(st.tuples(st.integers(0, 2), st.integers(1, 12)), min_size=1, max_size=4),
       st.sampled_from([1, 3, 5, 7]), st.integers(0, 2**32 - 1), st.sampled_from([1, 3]), st.integers(1, 30))
def test_startup_circuit_takes_the_most_expected_information_per_call(a, rounds, n_rule, seed, shots, cap):
    rng = np.random.default_rng(seed)
    records = [(k, m, int(rng.binomial(m, math.sin((2 * k + 1) * math.asin(math.sqrt(a))) ** 2)))
               for k, m in rounds]
    post = GridPosterior.from_records(records)
    ns = np.arange(n_rule, max(n_rule, min(3 * n_rule + 2, cap)) + 1, 2)  # none above the cap
    gains = dense_gain(records, ns, shots)
    n = startup_circuit(post, n_rule, cap=max(cap, n_rule), shots=shots)
    assert n in ns
    near_best = gains[list(ns).index(n)] >= gains.max() * (1 - 1e-6) - 1e-6  # the grid's own error ~1e-7
    if gains.max() < 2e-5:
        # E.g. after a shot at n = 3 the posterior is a low-degree trigonometric polynomial,
        # orthogonal to sin²(mθ) for every larger m: nothing to gain, the rule's n is kept.
        assert n == n_rule or near_best
    else:
        assert near_best
    assert startup_circuit(post, n_rule, cap=n_rule + 1.9) == n_rule  # n_rule + 2 not affordable


def test_chebae_startup_leaves_n_1_early_and_costs_less_at_a_03():
    # The rule alone waits at n = 1 until the hull fits a branch of n = 7 (a = 0.3 lies near
    # branch ends of n = 3 and 5): a median 135 shots of 10³ calls, each worth little.
    a, calls, seeds = 0.3, 1000, range(150)

    def runs(**options):
        out = [make_estimator("chebae", **options).estimate(
            ExactSampler(a, np.random.SeedSequence([s, 20261216])), Budget(max_oracle_calls=calls)) for s in seeds]
        first = [next(i for i, r in enumerate(e.records) if r[0]) for e in out]
        c = math.sqrt(np.mean([(e.value - a) ** 2 for e in out])) * calls / math.sqrt(a * (1 - a))
        return first, c

    first_rule, c_rule = runs(startup=0, dilute=False, near=None)
    first, c = runs()
    assert np.median(first_rule) > 100 and max(first) <= 25
    assert c <= 5.0 < c_rule


@pytest.mark.parametrize("finish", [2.0, 4.0])
def test_chebae_finish_leaves_room_for_that_many_rounds_of_the_last_circuit(finish):
    calls = 3000
    est = make_estimator("chebae", finish=finish).estimate(ExactSampler(0.3, 11), Budget(max_oracle_calls=calls))
    spent = 0
    for k, m, *_ in est.records:
        n = 2 * k + 1
        assert n == 1 or n <= (calls - spent) / finish
        spent += m * n
    # Without it the last circuits take more than that share of the calls left.
    plain = make_estimator("chebae").estimate(ExactSampler(0.3, 11), Budget(max_oracle_calls=calls))
    spent, over = 0, 0
    for k, m, *_ in plain.records:
        over += 2 * k + 1 > max(1.0, (calls - spent) / finish)
        spent += m * (2 * k + 1)
    assert over


def test_far_mode_against_the_weights_summed_by_hand():
    post = GridPosterior.from_records([(0, 30, 9), (2, 4, 2)])
    lo, hi = 0.3, 0.4
    mass, t_alt, share, t_main = post.far_mode(lo, hi, 1.0)
    far = [(t, w, lg) for t, w, lg in zip(post.t, post.w, post.log) if t < 0.2 or t > 0.5]
    assert mass == pytest.approx(sum(w for _, w, _ in far), rel=1e-12)
    assert t_alt == max(far, key=lambda x: x[2])[0]
    near = [(t, w) for t, w, _ in zip(post.t, post.w, post.log) if 0.2 <= t <= 0.5]
    assert t_main == pytest.approx(sum(t * w for t, w in near) / sum(w for _, w in near), rel=1e-12)


@pytest.mark.parametrize("a, calls", [(0.3, 10_000), (0.5, 1000), (0.01, 100_000)])
def test_chebae_keeps_its_reserve_of_calls_at_n_1(a, calls):
    chebae = make_estimator("chebae", reserve=0.02)
    est = chebae.estimate(ExactSampler(a, 5), Budget(max_oracle_calls=calls))
    at_one = sum(m for k, m, *_ in est.records if k == 0)
    last = max(m * (2 * k + 1) for k, m, *_ in est.records)
    assert at_one >= chebae.reserve * est.oracle_calls - last
    assert sum(m * (2 * k + 1) for k, m, *_ in est.records if k > 0) > 0.9 * calls  # not all at n = 1
    # Each deficit is taken in one round, not one shot at a time: after the first n > 1
    # (before it the rule itself stays at n = 1), at most one n = 1 round per other round.
    later = [r[0] for r in est.records][next(i for i, r in enumerate(est.records) if r[0]):]
    assert later.count(0) <= 1 + sum(1 for k in later if k)


@pytest.mark.parametrize("seed, calls, broken", [
    (555, 1000, {"alias_risk": 1e-2}),    # the first 12 coin flips all read 0
    (180, 10_000, {"alias_risk": 3e-2}),  # the first 8 all read 1
])
def test_chebae_reserve_pulls_back_a_run_settled_on_a_far_alias(seed, calls, broken):
    # The third pass' design (4 shots a round, no slack, no check rounds), with and without its reserve.
    a = 0.5
    third = {"shots": 4, "slack": 0.0, "check": None, "startup": 0, "dilute": False, "near": None, **broken}

    def run(**options):
        return make_estimator("chebae", **{**third, **options}).estimate(
            ExactSampler(a, np.random.SeedSequence([seed, 20261216])), Budget(max_oracle_calls=calls))

    bad = run(reserve=0.0)
    # Confidently wrong, and from the data, not the grid: the dense posterior of the same
    # records excludes a = 1/2 as well.
    assert abs(bad.value - a) > 0.3 and not bad.ci_low <= a <= bad.ci_high
    low, high = dense_hpd(bad.records, 0.975)
    assert not low <= a <= high
    good = run(reserve=0.02)
    assert good.ci_low <= a <= good.ci_high
    assert abs(good.value - a) * good.oracle_calls / math.sqrt(a * (1 - a)) <= 20
    # The check rounds, without any reserve, pull the same runs back too.
    checked = run(reserve=0.0, check=1e-4, gap=0.5)
    assert checked.ci_low <= a <= checked.ci_high
    assert abs(checked.value - a) * checked.oracle_calls / math.sqrt(a * (1 - a)) <= 20


@pytest.mark.parametrize("a", [0.0, 1.0])
def test_chebae_is_exact_at_the_ends(a):
    est = make_estimator("chebae").estimate(ExactSampler(a, 1), Budget(max_oracle_calls=1000))
    assert est.value == a and est.ci_low <= a <= est.ci_high and est.oracle_calls <= 1000


def test_fae_reports_the_posterior_hpd_at_half_the_miss_rate():
    est = make_estimator("fae").estimate(ExactSampler(0.5, np.random.SeedSequence([3, 1])),
                                         Budget(max_oracle_calls=1000))
    low, high = dense_hpd(est.records, 0.975)
    old_low, old_high = dense_hpd(est.records, 0.95)
    width = high - low
    assert (est.ci_low, est.ci_high) == pytest.approx((low, high), abs=0.01 * width)
    assert width > 1.05 * (old_high - old_low)   # the widening is not lost in the tolerance


def test_iqae_reports_the_posterior_in_its_window_at_half_the_miss_rate():
    sampler = lambda: ExactSampler(0.5, np.random.SeedSequence([5, 1]))  # noqa: E731
    budget = Budget(max_oracle_calls=1000)
    est = make_estimator("iqae").estimate(sampler(), budget)
    window = make_estimator("iqae", interval="window").estimate(sampler(), budget)
    assert window.records == est.records  # the interval does not steer the rounds
    t_lo, t_hi = angle_from_amplitude(window.ci_low), angle_from_amplitude(window.ci_high)
    low, high = dense_hpd(est.records, 0.975, t_lo, t_hi)
    assert (est.ci_low, est.ci_high) == pytest.approx((low, high), abs=0.01 * (high - low))



@pytest.mark.parametrize("budget", [{"max_oracle_calls": 100}, {"epsilon": 0.1}])
def test_chebae_widens_to_the_995_hpd_below_300_calls_and_says_so(budget):
    est = make_estimator("chebae").estimate(ExactSampler(0.5, np.random.SeedSequence([4, 1])), Budget(**budget))
    assert est.oracle_calls < 300 and est.notes and "99.5%" in est.notes[0]
    low, high = dense_hpd(est.records, 0.995)
    assert (est.ci_low, est.ci_high) == pytest.approx((low, high), abs=0.01 * (high - low))
    narrow_low, narrow_high = dense_hpd(est.records, 0.975)
    # 1.25 for a Gaussian posterior, 1.09 for this seed's skewed one; 5% is far beyond the
    # 1% tolerance above, so the reported interval is not the 97.5% HPD.
    assert high - low > 1.05 * (narrow_high - narrow_low)
    if budget.get("epsilon"):
        assert (est.ci_high - est.ci_low) / 2 <= 0.1   # epsilon holds for the widened interval


def test_chebae_checks_a_far_mode_by_its_share_of_the_second_moment_not_only_its_mass():
    # Seed 828 of the sweep at a = 0.01, 10⁴ calls, with slack 0.1: a chain of rare
    # outcomes leaves the truth a mode of mass < 10⁻⁴ but ~300 σ/N away.  Checking by mass
    # alone lets the run end there (463 σ/N, interval excluding the truth); the 3% share
    # of the second moment catches it.  (The fourth pass' design: no startup rounds, check rounds
    # against the highest far point; the ninth pass' check against all the far mass saves this run
    # by mass alone.)
    a, calls = 0.01, 10_000

    def run(**options):
        return make_estimator("chebae", slack=0.1, startup=0, dilute=False, check_target="mode", **NINTH,
                              **options).estimate(
            ExactSampler(a, np.random.SeedSequence([828, 20261216])), Budget(max_oracle_calls=calls))

    bad = run(share=1.0)
    sigma = math.sqrt(a * (1 - a))
    assert abs(bad.value - a) * calls / sigma > 300 and not bad.ci_low <= a <= bad.ci_high
    low, high = dense_hpd(bad.records, 0.975, t_hi=0.2, points=400_001)
    assert not low <= a <= high   # the data's own posterior, not the grid
    good = run()
    assert good.ci_low <= a <= good.ci_high and abs(good.value - a) * calls / sigma <= 20


def test_chebae_check_rounds_pull_back_a_run_the_data_pushed_to_an_alias():
    # Seed 781 of the fourth pass' 1,000-seed sweep at a = 0.9, 10³ calls: without its check
    # rounds that design (no startup rounds) ends 67 σ/N away with an interval that excludes
    # the truth.
    a, calls = 0.9, 1000

    def run(**options):
        return make_estimator("chebae", startup=0, dilute=False, check_target="mode", **NINTH, **options).estimate(
            ExactSampler(a, np.random.SeedSequence([781, 20261216])), Budget(max_oracle_calls=calls))

    sigma = math.sqrt(a * (1 - a))
    bad = run(check=None)
    assert abs(bad.value - a) * calls / sigma > 60 and not bad.ci_low <= a <= bad.ci_high
    low, high = dense_hpd(bad.records, 0.975)
    assert not low <= a <= high   # the data's own posterior, not the grid
    good = run()
    assert good.ci_low <= a <= good.ci_high and abs(good.value - a) * calls / sigma <= 20


@pytest.mark.parametrize("options", [{"check": 0.0}, {"check": 1.0}, {"share": 0.0}, {"share": 1.5},
                                     {"slack": -0.1}, {"slack": 0.5}, {"gap": -1.0}, {"reserve": 1.0},
                                     {"finish": 0.5}, {"startup": -1}, {"fit": "hulls"}, {"fit": 1},
                                     {"check_target": "modes"}, {"check_target": None},
                                     {"check_target": "mass-past-start"}, {"near": 0.0}, {"near": 1.0},
                                     {"near_gap": -0.1}, {"near_reach": 0.0}, {"near_reach": 1.5},
                                     {"near_shape": "stretched"}, {"near_shape": None}, {"check_hold": 1},
                                     {"check_hold": "false"}])
def test_chebae_refuses_options_outside_their_range(options):
    with pytest.raises(ValueError):
        make_estimator("chebae", **options)
