"""Diluted circuits Q^k A_s (chebae, eighth pass): the circuit against a statevector, the posterior
against a dense independent one, the branch placement, the records, and what they buy at a = 1/2."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from qiskit import QuantumCircuit
from qiskit.quantum_info import Statevector

from qrmc.run.estimators import Budget, ExactSampler, make_estimator
from qrmc.run.estimators.angles import angle_from_amplitude, circuit_probability, diluted_angle, dilution_efficiency, information
from qrmc.run.estimators.chebyshev import centring_scale
from qrmc.run.estimators.posterior import GridPosterior
from qrmc.run.grover import diluted_oracle, grover_power
from support.dense_posterior import dense_posterior


def _oracle() -> QuantumCircuit:
    """An entangling 3-qubit A whose objective's good and bad parts differ on the other qubits."""
    qc = QuantumCircuit(3)
    qc.ry(1.1, 0)
    qc.h(1)
    qc.cx(0, 2)
    qc.cry(0.7, 1, 2)
    qc.rz(0.4, 2)
    qc.cx(2, 0)
    return qc


def _prob_one(qc: QuantumCircuit, qubit: int) -> float:
    return float(Statevector(qc).probabilities([qubit])[1])


@pytest.mark.parametrize("good", [1, 0])
@pytest.mark.parametrize("scale", [0.3, 0.9, 0.9999])
def test_diluted_oracle_measures_the_diluted_grover_law(scale, good):
    a_circuit = _oracle()
    a = _prob_one(a_circuit, 2)
    diluted, objective = diluted_oracle(a_circuit, 2, scale, good)
    assert diluted.num_qubits == 4 and objective == 3
    amplitude = scale * (a if good else 1 - a)
    assert _prob_one(diluted, objective) == pytest.approx(amplitude, abs=1e-12)
    theta = math.asin(math.sqrt(amplitude))
    t = float(angle_from_amplitude(a))
    for k in (1, 2, 5):
        sv = _prob_one(grover_power(diluted, objective, k), objective)
        assert sv == pytest.approx(math.sin((2 * k + 1) * theta) ** 2, abs=1e-10), k
        assert sv == pytest.approx(float(circuit_probability(k, t, scale, good)), abs=1e-10), k


def test_diluted_oracle_refuses_bad_parameters():
    from qrmc.errors import InputError
    for scale, good in ((0.0, 1), (1.5, 1), (0.5, 2)):
        with pytest.raises(InputError):
            diluted_oracle(_oracle(), 2, scale, good)


@given(st.floats(0.0, 1.0), st.floats(1e-6, 1.0), st.sampled_from([0, 1]))
def test_diluted_angle_is_the_diluted_amplitude(t, scale, good):
    a = math.sin(math.pi * t / 2) ** 2
    expected = scale * (a if good else 1 - a)
    assert math.sin(math.pi * float(diluted_angle(t, scale, good)) / 2) ** 2 == pytest.approx(expected, abs=1e-12)


def test_posterior_of_diluted_records_matches_a_dense_one():
    sampler = ExactSampler(0.43, 5)
    records = [(0, 20, sampler.sample(0, 20)), (2, 10, sampler.sample(2, 10))]
    # (60, 0.99, 0): n = 121, finer than the 1,024-point grid, which is refined for it
    for k, scale, good in ((9, 0.93, 1), (14, 0.97, 0), (20, 0.985, 1), (60, 0.99, 0)):
        records.append((k, 6, sampler.sample_diluted(k, 6, scale, good), scale, good))
    post = GridPosterior.from_records(records)
    theta, w, a = dense_posterior(records)
    assert post.mean() == pytest.approx(float(w @ a), abs=2e-5)
    sd = math.sqrt(float(w @ (a * a)) - float(w @ a) ** 2)
    assert post.variance() ** 0.5 == pytest.approx(sd, rel=0.02)
    assert post.diluted and 41 in {n for n, _, _ in post.diluted}


@given(st.floats(0.02, 0.98), st.floats(1e-4, 0.02), st.integers(7, 400), st.sampled_from([0, 1]))
@settings(max_examples=300, deadline=None)
def test_centring_scale_centres_the_hull_on_the_nearest_branch(t_mid, half, n, good):
    lo, hi = t_mid - half, t_mid + half
    scale = centring_scale(n, lo, hi, good, floor=0.5, margin=0.0)
    ends = n * diluted_angle(np.array([lo, hi]), 1.0, good)
    middle = ends.sum() / 2
    if scale is None:
        return
    assert 0.5 <= scale <= 1 - 1e-12
    x, y = sorted(n * diluted_angle(np.array([lo, hi]), scale, good))
    branch = math.floor(middle - 0.5)
    # on the centre of the branch just below the undiluted place, and the hull inside it
    assert (x + y) / 2 == pytest.approx(branch + 0.5, abs=1e-9)
    assert branch <= x and y <= branch + 1


def test_dilution_efficiency_is_the_fisher_ratio():
    # Information about a per shot, numerically: (dp/da)² / (p(1 − p)) for the two circuits.
    def info(a, scale=1.0, good=1, k=6, h=1e-7):
        t = lambda x: float(angle_from_amplitude(x))  # noqa: E731
        p = float(circuit_probability(k, t(a), scale, good))
        dp = (float(circuit_probability(k, t(a + h), scale, good)) - float(circuit_probability(k, t(a - h), scale, good))) / (2 * h)
        return dp * dp / (p * (1 - p))
    for a in (0.05, 0.31, 0.5, 0.77):
        for scale, good in ((0.9, 1), (0.97, 0), (0.6, 1)):
            assert dilution_efficiency(scale, good, a) == pytest.approx(info(a, scale, good) / info(a), rel=1e-4)


def test_chebae_runs_diluted_circuits_and_records_them_exactly():
    est = make_estimator("chebae").estimate(ExactSampler(0.5, 3), Budget(max_oracle_calls=3000))
    diluted = [r for r in est.records if len(r) == 5]
    assert diluted and all(isinstance(r[3], float) and 0.8 <= r[3] < 1 and r[4] in (0, 1) for r in diluted)
    assert est.oracle_calls == sum(r[1] * (2 * r[0] + 1) for r in est.records) <= 3000
    back = json.loads(json.dumps(est.to_dict()))["records"]
    assert [tuple(r) for r in back] == list(est.records)  # every scale survives JSON exactly


class PlainSampler:
    """A user's sampler with Q^k A only."""

    def __init__(self, a, seed):
        self.inner = ExactSampler(a, seed)

    def sample(self, k, shots):
        return self.inner.sample(k, shots)


def test_a_sampler_without_diluted_circuits_gets_the_plain_design():
    est = make_estimator("chebae").estimate(PlainSampler(0.5, 3), Budget(max_oracle_calls=3000))
    plain = make_estimator("chebae", dilute=False).estimate(ExactSampler(0.5, 3), Budget(max_oracle_calls=3000))
    assert est.records == plain.records and all(len(r) == 3 for r in est.records)


def _cramer_rao_c(a, runs):
    """mean calls · sqrt(mean 1/info): the C an efficient estimator reaches on the circuits chosen
    (benchmarks/estimators_vs_qiskit.py's CR)."""
    return np.mean([r.oracle_calls for r in runs]) * math.sqrt(np.mean([1 / information(r.records, a) for r in runs]))


def test_dilution_lowers_the_cramer_rao_c_at_a_half():
    # Every odd n centres its Q^k A branch on a = 1/2, so the rule's n is held down by how far the
    # posterior lies from 1/2 (Cramér–Rao C 5.0 there, 4.2-4.6 elsewhere; docs/estimators.md).
    a, seeds = 0.5, range(60)
    with_ = [make_estimator("chebae").estimate(ExactSampler(a, np.random.SeedSequence([s, 8])),
                                               Budget(max_oracle_calls=1000)) for s in seeds]
    without = [make_estimator("chebae", dilute=False).estimate(ExactSampler(a, np.random.SeedSequence([s, 8])),
                                                               Budget(max_oracle_calls=1000)) for s in seeds]
    assert _cramer_rao_c(a, with_) < 0.95 * _cramer_rao_c(a, without)
    assert np.mean([r.ci_low <= a <= r.ci_high for r in with_]) >= 0.9


def _dense_hull_theta(records, level=0.99, points=200_001):
    theta, w, _ = dense_posterior(records, points)
    order = np.argsort(w)[::-1]
    keep = order[: np.searchsorted(np.cumsum(w[order]), level) + 1]
    return theta[keep].min(), theta[keep].max()


def test_every_diluted_circuit_holds_the_dense_posteriors_hull_in_one_branch():
    # Replay a run: before each diluted circuit, the 99% hull of an independent dense posterior,
    # mapped to that circuit's angle n·θ_s (θ_s written out in θ), lies in one branch [b, b + 1]
    # of n·θ_s/(π/2), up to the estimator grid's resolution.
    est = make_estimator("chebae").estimate(ExactSampler(0.5, np.random.SeedSequence([4, 8])),
                                            Budget(max_oracle_calls=3000))
    steps = [i for i, r in enumerate(est.records) if len(r) == 5]
    assert len(steps) >= 5
    for i in steps[:: max(1, len(steps) // 6)]:
        k, _, _, scale, good = est.records[i]
        n = 2 * k + 1
        lo, hi = _dense_hull_theta(est.records[:i])
        inner = (lambda th: np.sin(th) ** 2) if good else (lambda th: np.cos(th) ** 2)
        u = sorted(n * np.arcsin(np.sqrt(scale * inner(np.array([lo, hi])))) / (math.pi / 2))
        tol = 1e-4 * n  # the estimator's grid cells: ~1e-4 in t
        branch = math.floor((u[0] + u[1]) / 2)
        assert branch - tol <= u[0] and u[1] <= branch + 1 + tol, (i, n, scale, good, u)


def test_records_of_another_shape_are_refused_where_they_are_read():
    from qrmc.run.estimators import Estimate
    from qrmc.run.estimators.likelihood import pooled
    with pytest.raises(ValueError, match="diluted"):
        pooled([(0, 4, 1), (3, 1, 0, 0.9, 1)])  # maximum likelihood (MLAE, FAE, counts): Q^k A only
    with pytest.raises(ValueError, match="records are"):
        Estimate(0.5, 0.4, 0.6, 1, ((0, 1, 1, 0.5),), "chebae", 0.95)
    for bad in (dict(tries=2.5), dict(tries=True), dict(dilute_floor=1.0), dict(dilute=1), dict(place="middle")):
        with pytest.raises(ValueError):
            make_estimator("chebae", **bad)
