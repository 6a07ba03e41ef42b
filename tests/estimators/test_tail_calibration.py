"""benchmarks/tail_calibration.py: its counts and posterior-predicted counts against independent ones."""
import importlib.util
import json
import math
import os
import sys

import numpy as np
import pytest

from conftest import ROOT
from support.dense_posterior import dense_posterior

from qrmc.run.estimators import Budget, ExactSampler, make_estimator

sys.path.insert(0, os.path.join(ROOT, "benchmarks"))
spec = importlib.util.spec_from_file_location("tail_calibration", os.path.join(ROOT, "benchmarks", "tail_calibration.py"))
tail = importlib.util.module_from_spec(spec)
spec.loader.exec_module(tail)


@pytest.mark.parametrize("a", [0.5, 0.1])
def test_far_mass_matches_a_dense_posterior(monkeypatch, a):
    # Levels low enough that the far mass is large, so a wrong weight, side or scale would show.
    # The grid's points lie 0.3-1.2 σ/N apart near the value here, so its mass beyond K σ/N is
    # bracketed by the dense posterior's beyond K ± 1.5 σ/N.
    monkeypatch.setattr(tail, "LEVELS", (3, 6))
    calls, sigma = 400, math.sqrt(a * (1 - a))
    rows = tail.runs(("chebae", a, calls, 0, 3))
    for seed, (scaled, *far) in enumerate(rows):
        est = make_estimator("chebae").estimate(ExactSampler(a, np.random.SeedSequence([seed, 20261216])),
                                                Budget(max_oracle_calls=calls))
        assert scaled == pytest.approx((est.value - a) * est.oracle_calls / sigma, rel=1e-12)
        _, w, grid_a = dense_posterior(est.records)
        distance = np.abs(grid_a - est.value) * est.oracle_calls / sigma

        def beyond(level):
            return float(w[distance > level].sum())

        for level, mass in zip((3, 6), far):
            assert beyond(level + 1.5) <= mass <= beyond(level - 1.5)
        assert far[0] > 0.3 and far[1] < far[0]


def test_main_counts_runs_beyond_each_level(tmp_path):
    out = tmp_path / "tail.json"
    tail.main(["--json", str(out), "--estimators", "chebae;mc", "--points", "0.3:200", "--seeds", "6"])
    doc = json.loads(out.read_text())
    assert [(r["estimator"], r["runs"]) for r in doc["points"]] == [("chebae", 6), ("mc", 6)]
    sigma = math.sqrt(0.3 * 0.7)
    for row in doc["points"]:
        scaled = []
        for seed in range(6):
            est = make_estimator(row["estimator"]).estimate(
                ExactSampler(0.3, np.random.SeedSequence([seed, 20261216])), Budget(max_oracle_calls=200))
            scaled.append(abs(est.value - 0.3) * est.oracle_calls / sigma)
        assert row["worst"] == pytest.approx(max(scaled), rel=1e-12)
        assert row["rms"] == pytest.approx(math.sqrt(np.mean(np.square(scaled))), rel=1e-12)
        assert row["over_10"] == sum(s > 10 for s in scaled)


@pytest.mark.parametrize("args", [["--points", "1:1000"], ["--points", "0:1000"], ["--points", "0.5:0"],
                                  ["--seeds", "0"], ["--jobs", "0"]])
def test_bad_arguments_are_refused_before_any_run(tmp_path, args):
    with pytest.raises(SystemExit) as info:
        tail.main(["--json", str(tmp_path / "t.json"), *args])
    assert info.value.code == 2 and not (tmp_path / "t.json").exists()
