"""The runner: reads only files, simulates with Aer, estimates, resumes, and rejects bad input."""

import json
import math
import os
import shutil

import numpy as np
import pytest

from conftest import scene_path
from qrmc.compile.compiler import compile_scene
from qrmc.errors import InputError
from qrmc.run import RunSettings, run_folder
from qrmc.run.grover import grover_power
from qrmc.run.oracle_files import load_oracle, read_oracles
from qrmc.run.samplers import CircuitSampler, GroverCircuits
from qrmc.run.simulators import AerSimulatorBackend


@pytest.fixture(scope="module")
def tiny_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("c") / "tiny2d"
    compile_scene(scene_path("tiny2d"), str(out), profile="compact")
    return str(out)


def copy(tiny_dir, tmp_path):
    dst = tmp_path / "copy"
    shutil.copytree(tiny_dir, dst)
    return str(dst)


def test_circuit_sampler_matches_the_exact_grover_law(tiny_dir):
    _, entries = read_oracles(tiny_dir)
    sim = AerSimulatorBackend()
    for e in entries:
        qc = sim.prepare(load_oracle(e))
        a = sim.probability(qc, e.objective)
        if 0.02 < a < 0.5:
            entry, oracle = e, qc
            break
    theta = math.asin(math.sqrt(a))
    sampler = CircuitSampler(GroverCircuits(sim, oracle, entry.objective), np.random.SeedSequence(1))
    shots = 4000
    for k in (0, 2, 1, 3, 3, 6):  # out of order and repeated: every path through the state cache
        p = math.sin((2 * k + 1) * theta) ** 2
        ones = sampler.sample(k, shots)
        sigma = math.sqrt(shots * p * (1 - p)) + 1
        assert abs(ones - shots * p) < 5 * sigma, (k, ones, shots * p)


def _sampled_oracle(tiny_dir, low=0.02, high=0.5):
    _, entries = read_oracles(tiny_dir)
    sim = AerSimulatorBackend()
    for e in entries:
        qc = sim.prepare(load_oracle(e))
        if low < sim.probability(qc, e.objective) < high and qc.num_qubits > 4:
            return sim, qc, e.objective
    raise AssertionError("no oracle in range")


def test_kept_states_equal_the_circuits_run_from_zero(tiny_dir):
    from qiskit.quantum_info import Statevector
    sim, oracle, objective = _sampled_oracle(tiny_dir)
    kept = GroverCircuits(sim, oracle, objective, reuse_states=True)
    fresh = GroverCircuits(sim, oracle, objective, reuse_states=False)
    order = (0, 3, 1, 5, 5, 2, 8)
    for i, k in enumerate(order):
        assert kept.ones(k, 500, seed=i) == fresh.ones(k, 500, seed=i), k  # same state, same seed
    for k in (3, 5, 8):
        direct = Statevector(grover_power(oracle, objective, k).remove_final_measurements(inplace=False))
        assert np.allclose(kept.kept_states()[k], direct.data, atol=1e-10), k
    # kept: 3 from 0, then 2 (3 -> 5), 0, 0, 2 (0 -> 2), 3 (5 -> 8); from scratch: the sum of all k
    assert kept.iterations == 3 + 2 + 2 + 3 and fresh.iterations == sum(order)


def test_state_cache_is_bounded_and_noise_turns_reuse_off(tiny_dir):
    sim, oracle, objective = _sampled_oracle(tiny_dir)
    small = GroverCircuits(sim, oracle, objective, max_state_bytes=2 * 16 * 2**oracle.num_qubits)
    for k in (1, 2, 3, 4):
        small.ones(k, 10, seed=k)
    assert sorted(small.kept_states()) == [3, 4]
    small.ones(2, 10, seed=9)  # evicted: recomputed from A
    assert small.iterations == 1 + 1 + 1 + 1 + 2
    from qiskit_aer.noise import NoiseModel, depolarizing_error
    noise = NoiseModel()
    noise.add_all_qubit_quantum_error(depolarizing_error(0.01, 1), ["u", "h"])
    noisy = GroverCircuits(AerSimulatorBackend(noise_model=noise), oracle, objective)
    assert not noisy.reuse_states


def test_grover_power_zero_is_the_oracle():
    from qiskit import QuantumCircuit
    a = QuantumCircuit(2)
    a.ry(0.3, 1)
    assert grover_power(a, 1, 0) == a
    with pytest.raises(ValueError):
        grover_power(a, 1, -1)


def test_exact_and_circuit_modes_agree_statistically(tmp_path):
    text = open(scene_path("tiny2d")).read() + "pixels: {cells: [[1, 1], [2, 1], [1, 2]]}\n"
    (tmp_path / "few.yaml").write_text(text)
    src = str(tmp_path / "few")
    compile_scene(str(tmp_path / "few.yaml"), src, profile="compact")
    kw = dict(estimator="iqae", epsilon=0.03)
    ex = run_folder(src, RunSettings(mode="exact", **kw), str(tmp_path / "ex"))
    ci = run_folder(src, RunSettings(mode="circuit", **kw), str(tmp_path / "ci"))
    by = {r["file"]: r for r in ci.records}
    diffs = []
    for r in ex.records:
        c = by[r["file"]]
        assert r["exact_a"] == pytest.approx(c["exact_a"], abs=1e-12)
        half = max(r["ci"][1] - r["ci"][0], c["ci"][1] - c["ci"][0])
        diffs.append(abs(r["estimate"] - c["estimate"]) <= half + 1e-9)
    assert np.mean(diffs) >= 0.9


def test_results_are_complete_and_deduplicated(tiny_dir, tmp_path):
    res = run_folder(copy(tiny_dir, tmp_path), RunSettings(estimator="iqae", epsilon=0.01))
    manifest, entries = read_oracles(tiny_dir)
    assert len(res.records) == len(entries)
    assert res.simulations == len({e.key for e in entries}) < len(entries)
    lm = np.load(os.path.join(res.out_dir, "lightmap.npy"))
    assert lm.shape == (4, 4, 3)
    for r in res.records:
        assert 0 <= r["ci"][0] <= r["estimate"] <= r["ci"][1] <= 1
        assert r["oracle_calls"] == sum(rec[1] * (2 * rec[0] + 1) for rec in r["records"])
        assert r["value"] == pytest.approx(r["estimate"] * 2.0)  # tiny2d: s = 2, emission scale 1
        assert abs(r["estimate"] - r["exact_a"]) <= max(0.02, r["ci"][1] - r["ci"][0])
        assert lm[tuple(r["pixel"]) + ("rgb".index(r["channel"]),)] == r["value"]


def test_chebae_run_holds_the_classical_reference_in_its_intervals(tiny_dir, tmp_path):
    from qrmc.compile.scene.loader import load_scene
    from qrmc.compile.walk.walk_model import build_walk
    from qrmc.reference import reference_lightmap
    reference, _ = reference_lightmap(build_walk(load_scene(scene_path("tiny2d"))), "exponential")
    res = run_folder(copy(tiny_dir, tmp_path), RunSettings(estimator="chebae", max_oracle_calls=1000, epsilon=None))
    inside = 0
    for r in res.records:
        assert r["estimator"] == "chebae" and r["oracle_calls"] <= 1000
        ref = reference[tuple(r["pixel"]) + ("rgb".index(r["channel"]),)]
        inside += r["value_ci"][0] <= ref <= r["value_ci"][1]
        assert abs(r["value"] - ref) <= 0.02
    # 97.5% intervals: ~1 miss in 48 expected; 45 leaves room for a few.
    assert inside >= 45


def test_same_content_pixels_use_independent_streams(tiny_dir, tmp_path):
    res = run_folder(copy(tiny_dir, tmp_path), RunSettings(estimator="mc", max_oracle_calls=500, epsilon=None))
    _, entries = read_oracles(tiny_dir)
    groups = {}
    for e in entries:
        groups.setdefault(e.key, []).append(e.file)
    recs = {r["file"]: r for r in res.records}
    shared = [g for g in groups.values() if len(g) > 1 and 0.05 < recs[g[0]]["exact_a"] < 0.95]
    assert shared
    assert any(recs[g[0]]["records"] != recs[g[1]]["records"] for g in shared)


def test_resume_after_interrupt_and_torn_line(tiny_dir, tmp_path, monkeypatch):
    import qrmc.run.runner as run_mod
    src = copy(tiny_dir, tmp_path)
    settings = RunSettings(estimator="iqae", epsilon=0.02, seed=3)
    full = {r["file"]: r for r in run_folder(src, settings, str(tmp_path / "full")).records}
    real = run_mod.estimate_group
    calls = {"n": 0}

    def flaky(group, s, *rest):
        calls["n"] += 1
        if calls["n"] == 4:
            raise KeyboardInterrupt
        return real(group, s, *rest)

    monkeypatch.setattr(run_mod, "estimate_group", flaky)
    out = tmp_path / "part"
    with pytest.raises(KeyboardInterrupt):
        run_folder(src, settings, str(out))
    lines = (out / "results.jsonl").read_text().splitlines()
    assert 0 < len(lines) < len(full)
    with open(out / "results.jsonl", "a") as fh:
        fh.write('{"file": "px_9_9_r.qa')  # a torn line, as a crash mid-write would leave
    monkeypatch.setattr(run_mod, "estimate_group", real)
    res = run_folder(src, settings, str(out))
    assert res.skipped == len(lines)
    got = {r["file"]: r for r in res.records}
    assert got.keys() == full.keys()
    for name, r in full.items():  # seeded per manifest index: identical whether resumed or not
        assert got[name]["estimate"] == r["estimate"] and got[name]["records"] == r["records"]
    with pytest.raises(InputError):
        run_folder(src, RunSettings(estimator="mlae", epsilon=0.02, seed=3), str(out))


def test_workers_give_the_same_results(tiny_dir, tmp_path):
    src = copy(tiny_dir, tmp_path)
    s = RunSettings(estimator="fae", epsilon=0.02, seed=5)
    one = {r["file"]: r["estimate"] for r in run_folder(src, s, str(tmp_path / "a")).records}
    two = {r["file"]: r["estimate"] for r in run_folder(src, s, str(tmp_path / "b"), workers=2).records}
    assert one == two


def test_bad_inputs_name_the_file(tiny_dir, tmp_path):
    with pytest.raises(InputError, match="no manifest"):
        run_folder(str(tmp_path), RunSettings())
    src = copy(tiny_dir, tmp_path)
    man = os.path.join(src, "manifest.json")
    doc = json.load(open(man))
    open(man, "w").write("{ not json")
    with pytest.raises(InputError, match="corrupt manifest"):
        run_folder(src, RunSettings())
    bad = dict(doc)
    bad["files"] = [dict(doc["files"][0], objective=99)] + doc["files"][1:]
    json.dump(bad, open(man, "w"))
    with pytest.raises(InputError, match="objective qubit 99"):
        run_folder(src, RunSettings())
    json.dump(doc, open(man, "w"))
    victim = next(e["file"] for e in doc["files"] if not e["trivially_zero"])
    with open(os.path.join(src, victim), "a") as fh:
        fh.write("\ncx q[0] q[1];\n")
    with pytest.raises(InputError) as info:
        run_folder(src, RunSettings(), str(tmp_path / "r"), fresh=True)
    assert victim in str(info.value)


def test_noise_model_runs_in_circuit_mode_only(tmp_path):
    from qiskit_aer.noise import NoiseModel, depolarizing_error
    text = open(scene_path("tiny2d")).read() + "pixels: {cells: [[1, 1]]}\n"
    (tmp_path / "one.yaml").write_text(text)
    src = str(tmp_path / "one")
    compile_scene(str(tmp_path / "one.yaml"), src, profile="portable")
    noise = NoiseModel()
    noise.add_all_qubit_quantum_error(depolarizing_error(0.05, 2), ["cx"])
    path = tmp_path / "noise.json"
    path.write_text(json.dumps(noise.to_dict(serializable=True)))
    with pytest.raises(InputError, match="--mode circuit"):
        run_folder(src, RunSettings(mode="exact", noise=str(path)))
    clean = run_folder(src, RunSettings(mode="circuit", estimator="mc", max_oracle_calls=1000, epsilon=None),
                       str(tmp_path / "clean"))
    noisy = run_folder(src, RunSettings(mode="circuit", estimator="mc", max_oracle_calls=1000, epsilon=None,
                                        noise=str(path)), str(tmp_path / "noisy"))
    exact = run_folder(src, RunSettings(mode="exact", estimator="mc", max_oracle_calls=10, epsilon=None),
                       str(tmp_path / "exact"))
    a = {r["file"]: r["exact_a"] for r in exact.records}
    # depolarising noise pulls Pr(1) towards 1/2: the noisy estimates move away from the exact value
    moved = [abs(n["estimate"] - a[n["file"]]) for n in noisy.records if a[n["file"]] < 0.3]
    kept = [abs(c["estimate"] - a[c["file"]]) for c in clean.records if a[c["file"]] < 0.3]
    assert moved and np.mean(moved) > np.mean(kept) + 0.02
    bad = tmp_path / "bad.json"
    bad.write_text("not json")
    with pytest.raises(InputError, match="noise model"):
        run_folder(src, RunSettings(mode="circuit", noise=str(bad)))


def test_circuit_sampler_matches_the_diluted_grover_law(tiny_dir):
    from qiskit.quantum_info import Statevector
    from qrmc.run.grover import diluted_oracle
    sim, oracle, objective = _sampled_oracle(tiny_dir)
    a = sim.probability(oracle, objective)
    circuits = GroverCircuits(sim, oracle, objective)
    sampler = CircuitSampler(circuits, np.random.SeedSequence(2))
    shots = 4000
    for scale, good in ((0.9, 1), (0.95, 0), (0.9, 1)):  # the last one again: from the kept oracle
        theta = math.asin(math.sqrt(scale * (a if good else 1 - a)))
        for k in (0, 3, 1, 4):
            p = math.sin((2 * k + 1) * theta) ** 2
            ones = sampler.sample_diluted(k, shots, scale, good)
            assert abs(ones - shots * p) < 5 * (math.sqrt(shots * p * (1 - p)) + 1), (scale, good, k)
    # Each runs from zero (k iterations) and keeps no state, so the plain budget is the only one.
    fresh = GroverCircuits(sim, oracle, objective)
    before = fresh.iterations
    fresh.ones_diluted(5, 10, 1, 0.9, 1)
    assert fresh.iterations - before == 5 and not fresh.diluted(0.9, 1).kept_states()
    # and the circuit it runs is Q^k A_s of the diluted oracle
    diluted, obj = diluted_oracle(oracle, objective, 0.9, 1)
    built = fresh.diluted(0.9, 1)._from_zero(5)
    direct = Statevector(grover_power(diluted, obj, 5).remove_final_measurements(inplace=False))
    assert np.allclose(Statevector(built).data, direct.data, atol=1e-10)
