"""benchmarks/trace_estimator.py: its per-round view of a run against independent computations."""
import importlib.util
import math
import os
import sys

import numpy as np
import pytest
from scipy.special import xlog1py, xlogy

from conftest import ROOT
from support.dense_posterior import circuit_law

from qrmc.run.estimators import Budget, ExactSampler, make_estimator


sys.path.insert(0, os.path.join(ROOT, "benchmarks"))
spec = importlib.util.spec_from_file_location("trace_estimator", os.path.join(ROOT, "benchmarks", "trace_estimator.py"))
trace_estimator = importlib.util.module_from_spec(spec)
spec.loader.exec_module(trace_estimator)


def test_the_trace_of_the_ninth_pass_run_469():
    # The docs' account of seed 469 (a = 1/2, 10⁴ calls, the ninth pass' design): the 81st circuit (round 80,
    # n = 363) reads the outcome the truth makes unlikely; the truth then lies outside the hull.
    out = trace_estimator.trace("chebae@near=null,alias_risk=0.01,check_hold=false", 0.5, 10_000, 469)
    est = make_estimator("chebae", near=None, alias_risk=0.01, check_hold=False).estimate(ExactSampler(0.5, np.random.SeedSequence([469, 20261216])),
                                                       Budget(max_oracle_calls=10_000))
    assert [(r["n"], r["shots"], r["ones"]) for r in out["rounds"]] == [(2 * k + 1, m, h) for k, m, h, *_ in est.records]
    assert out["rounds"][-1]["calls"] == est.oracle_calls
    assert out["error_sigma_per_n"] == pytest.approx(abs(est.value - 0.5) * est.oracle_calls / 0.5, rel=1e-12)
    assert not out["covered"]
    # The truth's log density below the peak, from a dense posterior (uniform in θ, so in t too)
    theta = np.linspace(0, math.pi / 2, 400_001)
    for i in (80, 81, 95):
        log = np.zeros(theta.size)
        for k, m, h, *dilution in est.records[:i]:   # the binomial coefficient cancels below
            p = circuit_law(theta, k, *dilution)
            log += xlogy(h, p) + xlog1py(m - h, -p)
        here = np.interp(math.pi / 4, theta, log) - log.max()
        assert out["rounds"][i]["truth_log_density"] == pytest.approx(here, abs=0.1)  # grid: 24 points a branch
    before, after = out["rounds"][80], out["rounds"][81]
    assert before["truth_outside"] == 0 and after["truth_outside"] == pytest.approx(0.18, abs=0.01)
    assert before["truth_log_density"] > -3 and after["truth_log_density"] < -7


@pytest.mark.parametrize("argv", [["--a", "1", "--calls", "10", "--seed", "0"],
                                  ["--a", "0.5", "--calls", "0", "--seed", "0"],
                                  ["--a", "0.5", "--calls", "10", "--seed", "-1"],
                                  ["--a", "0.5", "--calls", "10", "--seed", "0", "--estimator", "chebae@near=5"],
                                  ["--a", "0.5", "--calls", "10", "--seed", "0", "--estimator", "nosuch"],
                                  ["--a", "0.5", "--calls", "10", "--seed", "0", "--estimator", "chebae@bogus=1"]])
def test_bad_arguments_exit_2(argv, tmp_path):
    with pytest.raises(SystemExit) as stop:
        trace_estimator.main([*argv, "--json", str(tmp_path / "out.json")])
    assert stop.value.code == 2 and not (tmp_path / "out.json").exists()
