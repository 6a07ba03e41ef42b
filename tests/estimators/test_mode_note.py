"""The note on separate posterior modes: the grid's HPD runs against a dense scipy posterior, and
the note on runs whose value sits on an alias (MLAE at a = 1/2), not on single-mode runs."""
import math

import numpy as np
import pytest

from qrmc.run.estimators import Budget, ExactSampler, make_estimator
from qrmc.run.estimators.posterior import GridPosterior, mode_note
from support.dense_posterior import dense_posterior

pytestmark = pytest.mark.filterwarnings("error")

MODE = "separate modes"


def dense_modes(records, level, points=400_001):
    """Independent model: the runs of the dense posterior's HPD set, (t_lo, t_hi, mass)."""
    pooled = {}
    for k, m, h, *dilution in records:
        key = (k, *dilution)
        pooled[key] = np.add(pooled.get(key, (0, 0)), (m, h))
    theta, w, _ = dense_posterior([(key[0], m, h, *key[1:]) for key, (m, h) in pooled.items()], points)
    t = theta / (math.pi / 2)
    order = np.argsort(w)[::-1]
    keep = np.zeros(points, dtype=bool)
    keep[order[: np.searchsorted(np.cumsum(w[order]), level) + 1]] = True
    edge = np.flatnonzero(np.diff(np.concatenate(([0], keep.astype(np.int8), [0]))))
    return [(t[i0], t[i1 - 1], w[i0:i1].sum()) for i0, i1 in zip(edge[::2], edge[1::2])]


def clusters(modes):
    """The note's rule, restated: runs closer than the wider one's width are one mode."""
    out = []
    for lo, hi, mass in modes:
        if out and lo - out[-1][1] < max(hi - lo, out[-1][1] - out[-1][0]):
            out[-1] = (out[-1][0], hi, out[-1][2] + mass)
        else:
            out.append((lo, hi, mass))
    return out


@pytest.mark.parametrize("records", [
    [(1, 20, 10)],                        # n = 3 alone at p = 1/2: t = 1/6, 1/2, 5/6
    [(0, 3, 1), (2, 12, 6)],              # n = 1 leaves two of n = 5's peaks near a = 1/3
    [(0, 30, 9), (1, 30, 20), (4, 12, 7)],  # one mode
])
def test_hpd_modes_match_a_dense_posterior(records):
    want = dense_modes(records, 0.99)
    got = GridPosterior.from_records(records).hpd_modes(0.99)
    assert len(got) == len(want)
    for (lo, hi, mass), (dlo, dhi, dmass) in zip(got, want):
        assert lo == pytest.approx(dlo, abs=0.01 * (dhi - dlo) + 2e-3)
        assert hi == pytest.approx(dhi, abs=0.01 * (dhi - dlo) + 2e-3)
        assert mass == pytest.approx(dmass, abs=5e-3)


def test_mode_note_names_the_mass_away_from_the_value():
    records = [(1, 20, 10)]
    post = GridPosterior.from_records(records)
    value = float(np.sin(math.pi / 12) ** 2)  # t = 1/6, one of the three peaks
    note = mode_note(post, value, 0.95, "x")
    assert note is not None and MODE in note and "3 separate modes" in note
    away = sum(m for lo, hi, m in dense_modes(records, 0.99) if not lo <= 1 / 6 <= hi)
    assert f"{away:.1%}" in note  # two of three equal peaks: 2/3 of the 99% lies elsewhere


def test_mlae_run_on_an_alias_at_a_half_says_so():
    # Seed 675 (1,000-seed sweep, sixth pass): 942.7 sigma/N, the estimate on a ≈ 0.016.
    a = 0.5
    est = make_estimator("mlae").estimate(ExactSampler(a, np.random.SeedSequence([675, 20261216])),
                                          Budget(max_oracle_calls=1000))
    assert abs(est.value - a) > 0.4 and est.ci_low <= a <= est.ci_high
    notes = [n for n in est.notes if MODE in n]
    assert len(notes) == 1
    # The dense posterior agrees that the truth's neighbourhood holds more than the note's 1%.
    theta, w, amp = dense_posterior(est.records)
    assert w[np.abs(amp - a) < 0.05].sum() > 0.01


def test_no_mode_note_on_a_single_mode():
    for name, a, seed in (("mc", 0.3, 0), ("chebae", 0.3, 0), ("chebae", 0.01, 1), ("bae", 0.5, 2)):
        est = make_estimator(name).estimate(ExactSampler(a, np.random.SeedSequence([seed, 20261216])),
                                            Budget(max_oracle_calls=1000))
        assert not [n for n in est.notes if MODE in n], (name, a, seed)
        if any(r[0] for r in est.records):
            assert len(clusters(dense_modes(est.records, 0.99))) == 1, (name, a, seed)


def test_mode_note_flags_every_far_alias_of_mlae_at_a_half():
    # The sixth pass' worst runs (up to 943 sigma/N) were MLAE's values on an alias while the
    # interval held the truth: the note must mark each of them.
    a, calls, far, flagged, noted = 0.5, 1000, 0, 0, 0
    for seed in range(200):
        est = make_estimator("mlae").estimate(ExactSampler(a, np.random.SeedSequence([seed, 20261216])),
                                              Budget(max_oracle_calls=calls))
        has = any(MODE in n for n in est.notes)
        noted += has
        if abs(est.value - a) * est.oracle_calls / math.sqrt(a * (1 - a)) > 100:
            far += 1
            flagged += has
    # Measured: 15 of the 200 runs carry the note, 5 of them beyond 100 sigma/N (up to 883).
    assert far >= 3 and flagged == far
    assert noted <= 40
