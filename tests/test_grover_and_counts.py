"""`qrmc grover` writes Q^k A files that behave as sin^2((2k+1) theta); `qrmc estimate` reads counts back."""

import json
import math
import os

import numpy as np
import pytest
from click.testing import CliRunner

from conftest import scene_path
from qrmc.cli import cli
from qrmc.compile.compiler import compile_scene
from qrmc.errors import InputError
from qrmc.qasm.reader import load_qasm_circuit
from qrmc.run.counts import estimate_folder, estimate_from_records
from qrmc.run.simulators import AerSimulatorBackend


@pytest.fixture(scope="module")
def few(tmp_path_factory):
    base = tmp_path_factory.mktemp("g")
    text = open(scene_path("tiny2d")).read() + "pixels: {cells: [[1, 1], [2, 2]]}\n"
    (base / "few.yaml").write_text(text)
    out = base / "few"
    compile_scene(str(base / "few.yaml"), str(out))
    return str(out)


def test_grover_files_follow_the_amplitude_law(few, tmp_path):
    out = tmp_path / "gr"
    res = CliRunner().invoke(cli, ["grover", few, "-k", "0", "-k", "1", "-k", "3", "-o", str(out), "--quiet"])
    assert res.exit_code == 0, res.output
    doc = json.load(open(out / "grover.json"))
    sim = AerSimulatorBackend()
    by_oracle = {}
    for f in doc["files"]:
        qc = sim.prepare(load_qasm_circuit(os.path.join(out, f["file"])))
        qc.remove_final_measurements()
        by_oracle.setdefault(f["oracle"], {})[f["k"]] = sim.probability(qc, f["objective"])
    checked = 0
    for oracle, probs in by_oracle.items():
        a = probs[0]
        theta = math.asin(math.sqrt(a))
        for k, p in probs.items():
            assert abs(p - math.sin((2 * k + 1) * theta) ** 2) < 1e-9, (oracle, k)
        checked += a > 1e-6
    assert checked


def test_estimate_from_counts_recovers_the_amplitude(few, tmp_path):
    rng = np.random.default_rng(0)
    man = json.load(open(os.path.join(few, "manifest.json")))
    entry = next(e for e in man["files"] if not e["trivially_zero"])
    sim = AerSimulatorBackend()
    qc = sim.prepare(load_qasm_circuit(os.path.join(few, entry["file"])))
    qc.remove_final_measurements()
    a = sim.probability(qc, entry["objective"])
    theta = math.asin(math.sqrt(a))
    counts = []
    for k in (0, 1, 2, 4, 8):
        ones = int(rng.binomial(200, math.sin((2 * k + 1) * theta) ** 2))
        counts.append({"file": entry["file"], "k": k, "counts": {"0": 200 - ones, "1": ones}})
    path = tmp_path / "counts.json"
    path.write_text(json.dumps({"format": "qrmc-counts/1", "counts": counts}))
    doc = estimate_folder(few, str(path), str(tmp_path / "est"))
    rec = doc["records"][0]
    assert rec["ci"][0] <= a <= rec["ci"][1]
    assert abs(rec["estimate"] - a) < 0.02
    assert rec["oracle_calls"] == 200 * (1 + 3 + 5 + 9 + 17)
    assert os.path.exists(tmp_path / "est" / "lightmap.npy")


def test_estimate_edges_are_finite():
    for recs in ([(0, 100, 0)], [(0, 100, 100)], [(0, 50, 0), (3, 50, 0)]):
        a, lo, hi, _ = estimate_from_records(recs)
        assert all(math.isfinite(v) for v in (a, lo, hi)) and 0 <= lo <= a <= hi <= 1


@pytest.mark.parametrize("bad,field", [
    ({"format": "nope"}, "format"),
    ({"format": "qrmc-counts/1", "counts": [{"file": "zz.qasm", "k": 0, "counts": {"0": 1}}]}, "counts[0].file"),
    ({"format": "qrmc-counts/1", "counts": [{"file": None, "k": -1, "counts": {"0": 1}}]}, "counts[0].file"),
    ({"format": "qrmc-counts/1", "counts": [{"file": "F", "k": -1, "counts": {"0": 1}}]}, "counts[0].k"),
    ({"format": "qrmc-counts/1", "counts": [{"file": "F", "k": 0, "counts": {"00": 3, "11": 1}}]}, "counts[0].counts"),
    ({"format": "qrmc-counts/1", "counts": [{"file": "F", "k": 0, "counts": {"1": -2}}]}, "counts[0].counts.1"),
])
def test_counts_that_do_not_fit_are_refused(few, tmp_path, bad, field):
    man = json.load(open(os.path.join(few, "manifest.json")))
    text = json.dumps(bad).replace('"F"', json.dumps(man["files"][0]["file"]))
    path = tmp_path / "c.json"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        estimate_folder(few, str(path), str(tmp_path / "e"))
    assert info.value.field == field and "c.json" in str(info.value)
    res = CliRunner().invoke(cli, ["estimate", few, "--counts", str(path), "-o", str(tmp_path / "e2")])
    assert res.exit_code == 2
