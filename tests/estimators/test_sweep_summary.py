"""The sweep's summary figures against independent computations (the benchmark script itself)."""
import importlib.util
import math
import os

import numpy as np
import pytest

from conftest import ROOT

spec = importlib.util.spec_from_file_location("estimators_vs_qiskit",
                                              os.path.join(ROOT, "benchmarks", "estimators_vs_qiskit.py"))
sweep = importlib.util.module_from_spec(spec)
spec.loader.exec_module(sweep)


@pytest.mark.parametrize("tail", [0.0, 0.02])
def test_standard_error_of_c_matches_a_bootstrap(tail):
    rng = np.random.default_rng(7)
    a, n, calls = 0.3, 1000, 10_000
    errors = rng.normal(0, 2e-4, n)
    heavy = rng.random(n) < tail  # a few runs four times as far off, as alias tails are
    errors[heavy] *= 4
    point = sweep.summarise(a, errors, [calls] * n, [True] * n, [1e-4] * n)
    spread = math.sqrt(a * (1 - a))
    assert point["C"] == pytest.approx(math.sqrt(np.mean(errors ** 2)) * calls / spread, rel=1e-12)
    boot = [math.sqrt(np.mean(rng.choice(errors, n) ** 2)) * calls / spread for _ in range(4000)]
    assert point["C_se"] == pytest.approx(np.std(boot), rel=0.1)


def test_runs_over_20_counts_each_run_by_its_own_calls():
    a, spread = 0.5, 0.5
    errors = [0.0009, -0.002, 0.0005, 0.03]
    calls = [10_000, 10_000, 30_000, 100]  # 18, 40, 30, 6 σ/N
    point = sweep.summarise(a, errors, calls, [True] * 4, [1e-3] * 4)
    assert point["runs_over_20"] == 2
