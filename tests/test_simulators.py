"""Simulator backends: DDSim against Aer on real oracles, Grover continuation on DDs, the auto rule,
device and thread selection, and the run options that must be refused before any work."""

import math

import numpy as np
import pytest
from click.testing import CliRunner

from conftest import scene_path
from qrmc.cli import cli
from qrmc.compile.compiler import compile_scene
from qrmc.errors import InputError
from qrmc.run.grover import grover_operator, repeat
from qrmc.run.oracle_files import load_oracle, read_oracles
from qrmc.run.simulators import (AUTO_DDSIM_CIRCUIT_QUBITS, AUTO_DDSIM_QUBITS, AerSimulatorBackend, DDSimBackend,
                                 aer_device, check_backend, choose_backend, make_simulator, threads_per_worker)

pytest.importorskip("mqt.ddsim")

# a few pixels per shipped scene: air cells, a surface cell, and a room2d cell beside the central block
SAMPLES = {"tiny2d": [[1, 1], [2, 2]], "mirror2d": [[1, 2]], "room2d": [[1, 1], [6, 6]]}


def _compile(tmp_path_factory, name, profile):
    text = open(scene_path(name)).read().replace("pixels: lightmap", "")
    cells = ", ".join(f"[{x}, {y}]" for x, y in SAMPLES[name])
    src = tmp_path_factory.mktemp(name) / f"{name}.yaml"
    src.write_text(text + f"\npixels: {{cells: [{cells}]}}\n")
    out = str(src.parent / "out")
    compile_scene(str(src), out, profile=profile)
    return out


@pytest.fixture(scope="module")
def oracles(tmp_path_factory):
    out = []
    for name in SAMPLES:
        profile = "compact" if name == "room2d" else "portable"  # both readers' gate sets
        _, entries = read_oracles(_compile(tmp_path_factory, name, profile))
        out += [(name, e) for e in entries if e.channel == "g"]
    return out


def test_ddsim_and_aer_agree_on_shipped_oracles(oracles):
    aer, dd = AerSimulatorBackend(), DDSimBackend()
    nonzero = 0
    for name, e in oracles:
        qc = load_oracle(e)
        pa = aer.probability(aer.prepare(qc), e.objective)
        pd = dd.probability(dd.prepare(qc), e.objective)
        assert abs(pa - pd) <= 1e-10, (name, e.file, pa, pd)
        nonzero += pa > 1e-6
    assert nonzero >= 3  # the comparison is not between zeros


def test_ddsim_grover_continuation_follows_the_amplitude_law(oracles):
    """Pr(1) after Q^k A, reached on DDs by continuing from kept states, is sin^2((2k+1) theta)
    with sin^2 theta from Aer; the binomial draw is seeded (same seed, same ones)."""
    name, e = next((n, e) for n, e in oracles if n == "tiny2d" and e.value_scale > 0)
    aer, dd = AerSimulatorBackend(), DDSimBackend()
    a = aer.probability(aer.prepare(load_oracle(e)), e.objective)
    assert 1e-4 < a < 1 - 1e-4
    theta = math.asin(math.sqrt(a))
    oracle = dd.prepare(load_oracle(e))
    q = dd.prepare(grover_operator(oracle, e.objective))
    ones, state = dd.run(oracle, e.objective, 100, seed=7, keep_state=True)
    for k in (1, 2, 3):
        _, state = dd.run(q, e.objective, 100, seed=7, initial=state, keep_state=True)
        p = dd._ones_probability(state, e.objective)
        assert abs(p - math.sin((2 * k + 1) * theta) ** 2) <= 1e-9
    again, _ = dd.run(oracle.compose(repeat(q, 3)), e.objective, 100_000, seed=11)
    assert again == dd.run(oracle.compose(repeat(q, 3)), e.objective, 100_000, seed=11)[0]
    assert abs(again / 100_000 - math.sin(7 * theta) ** 2) < 5 * math.sqrt(0.25 / 100_000)


def test_auto_rule_by_qubits_noise_and_availability():
    n = AUTO_DDSIM_QUBITS
    assert choose_backend("auto", n - 1, False, ddsim_ok=True) == "aer"
    assert choose_backend("auto", n, False, ddsim_ok=True) == "ddsim"
    assert choose_backend("auto", n + 5, True, ddsim_ok=True) == "aer"  # only Aer runs noise models
    assert choose_backend("auto", n + 5, False, ddsim_ok=False) == "aer"
    assert choose_backend("aer", 40, False, ddsim_ok=True) == "aer"
    assert choose_backend("ddsim", 3, False, ddsim_ok=True) == "ddsim"
    # circuit mode repeats the oracle k times, which grows a decision diagram: Aer up to 23 qubits
    c = AUTO_DDSIM_CIRCUIT_QUBITS
    assert c > n
    assert choose_backend("auto", n, False, mode="circuit", ddsim_ok=True) == "aer"
    assert choose_backend("auto", c - 1, False, mode="circuit", ddsim_ok=True) == "aer"
    assert choose_backend("auto", c, False, mode="circuit", ddsim_ok=True) == "ddsim"
    assert choose_backend("ddsim", 3, False, mode="circuit", ddsim_ok=True) == "ddsim"
    # --help states both thresholds (written out there, so the CLI need not import the simulators)
    text = " ".join(CliRunner().invoke(cli, ["run", "--help"]).output.split())
    assert f"ddsim from {n} qubits in exact mode, from {c} in circuit mode" in text


def test_device_and_threads_selection():
    assert aer_device("auto", ("CPU",)) == "CPU"
    assert aer_device("auto", ("CPU", "GPU")) == "GPU"
    assert aer_device("cpu", ("CPU", "GPU")) == "CPU"
    assert aer_device("gpu", ("CPU", "GPU")) == "GPU"
    with pytest.raises(InputError) as info:
        aer_device("gpu", ("CPU",))
    assert info.value.field == "--device"
    assert [threads_per_worker(w, cores=16) for w in (1, 2, 3, 16, 32)] == [16, 8, 5, 1, 1]
    sim = make_simulator("aer", device="cpu", threads=3)
    assert sim.backend.options.max_parallel_threads == 3 and sim.backend.options.device == "CPU"
    assert isinstance(make_simulator("ddsim"), DDSimBackend)


def test_backend_checks_name_the_option():
    for args, field in [(("nope", "auto", False), "--backend"), (("ddsim", "auto", True), "--backend"),
                        (("ddsim", "gpu", False), "--device"), (("aer", "tpu", False), "--device")]:
        with pytest.raises(InputError) as info:
            check_backend(*args)
        assert info.value.field == field
    check_backend("auto", "cpu", True)


@pytest.fixture(scope="module")
def tiny_one(tmp_path_factory):
    src = tmp_path_factory.mktemp("one") / "one.yaml"
    src.write_text(open(scene_path("tiny2d")).read() + "pixels: {cells: [[1, 1]]}\n")
    out = str(src.parent / "out")
    compile_scene(str(src), out, profile="compact")
    return out


@pytest.mark.parametrize("args, option", [
    (["--scheduler", "tcp://127.0.0.1:8786"], "--scheduler"),
    (["--executor", "dask", "--scheduler", "tcp://127.0.0.1:8786", "--workers", "2"], "--workers"),
    (["--executor", "dask", "--scheduler", "tcp://a b:1"], "--scheduler"),
    (["--backend", "ddsim", "--device", "gpu"], "--device"),
    (["--backend", "ddsim", "--mode", "circuit", "--noise", "NOISE"], "--backend"),
    (["--backend", "qpu"], "--backend"),
    (["--executor", "ray"], "--executor"),
    (["--workers", "0"], "--workers"),
])
def test_bad_run_option_combinations_exit_2_naming_the_option(tiny_one, tmp_path, args, option):
    noise = tmp_path / "noise.json"
    noise.write_text("{}")
    out = tmp_path / "res"
    args = [str(noise) if a == "NOISE" else a for a in args]
    res = CliRunner().invoke(cli, ["run", tiny_one, "-o", str(out), "--quiet", *args])
    assert res.exit_code == 2, res.output
    assert option in res.output
    assert "Traceback" not in res.output
    assert not out.exists()  # refused before anything was written


def test_gpu_request_without_gpu_exits_2(tiny_one, tmp_path):
    from qrmc.run.simulators import aer_devices
    if "GPU" in aer_devices():
        pytest.skip("this machine has a GPU")
    out = tmp_path / "res"
    res = CliRunner().invoke(cli, ["run", tiny_one, "-o", str(out), "--quiet", "--device", "gpu"])
    assert res.exit_code == 2 and "--device" in res.output and not out.exists()


def test_run_with_ddsim_matches_aer_records(tiny_one, tmp_path):
    from qrmc.run import RunSettings, run_folder
    base = dict(estimator="iqae", epsilon=0.02, seed=4)
    aer = {r["file"]: r for r in run_folder(tiny_one, RunSettings(backend="aer", **base), tmp_path / "a").records}
    dd = {r["file"]: r for r in run_folder(tiny_one, RunSettings(backend="ddsim", **base), tmp_path / "d").records}
    assert aer.keys() == dd.keys()
    for f, r in aer.items():
        assert dd[f]["backend"] == "ddsim" and r["backend"] == "aer"
        assert abs(dd[f]["exact_a"] - r["exact_a"]) <= 1e-10
    assert np.isfinite([r["estimate"] for r in dd.values()]).all()


def test_aer_ready_keeps_native_circuits_and_rewrites_the_rest():
    # a portable file (u3, cx) goes to the simulators as it is; an open-controlled gate is rewritten,
    # and both give the statevector Qiskit's own simulation of the original gives
    from qiskit import QuantumCircuit
    from qiskit.circuit.library import XGate
    from qiskit.quantum_info import Statevector

    from qrmc.run.simulators import aer_ready
    native = QuantumCircuit(3)
    native.u(0.3, 0.2, 0.1, 0)
    native.cx(0, 1)
    assert aer_ready(native) is native
    mixed = native.copy()
    mixed.h(2)
    mixed.append(XGate().control(2, ctrl_state=0b01), [0, 2, 1])
    ready = aer_ready(mixed)
    assert ready is not mixed and all(inst.operation.ctrl_state == 2 ** inst.operation.num_ctrl_qubits - 1
                                      for inst in ready.data if hasattr(inst.operation, "ctrl_state"))
    assert Statevector(ready).equiv(Statevector(mixed))
    aer = AerSimulatorBackend()
    want = float(Statevector(mixed).probabilities([1])[1])
    assert abs(aer.probability(aer.prepare(mixed), 1) - want) < 1e-12


def test_prepare_repeated_is_the_same_operator_in_fewer_instructions(oracles):
    # Aer's noiseless Grover operator, two-qubit blocks as unitaries, against Qiskit's Operator of
    # the operator as written; with a noise model it stays gate for gate (the noise names the gates)
    from qiskit.quantum_info import Operator
    from qiskit_aer.noise import NoiseModel, depolarizing_error

    name, e = next((n, e) for n, e in oracles if n == "tiny2d" and e.value_scale > 0)
    aer = AerSimulatorBackend()
    q = grover_operator(aer.prepare(load_oracle(e)), e.objective)
    blocks = aer.prepare_repeated(q)
    assert {"unitary"} <= set(blocks.count_ops()) and len(blocks.data) < len(q.data) / 2
    assert Operator(blocks).equiv(Operator(q), atol=1e-9)
    noise = NoiseModel()
    noise.add_all_qubit_quantum_error(depolarizing_error(0.01, 2), ["cx"])
    assert AerSimulatorBackend(noise_model=noise).prepare_repeated(q) == aer.prepare(q)
    # the shots of Q^3 A with the blocks follow sin²(7θ) of Aer's exact sin²θ
    oracle = aer.prepare(load_oracle(e))
    theta = math.asin(math.sqrt(aer.probability(oracle, e.objective)))
    shots = 40_000
    ones, _ = aer.run(oracle.compose(repeat(blocks, 3)), e.objective, shots, seed=3)
    p = math.sin(7 * theta) ** 2
    assert abs(ones / shots - p) <= 5 * math.sqrt(p * (1 - p) / shots) + 1e-9


def test_repeat_matches_composing_and_keeps_loose_bits_and_phase():
    from qiskit import QuantumCircuit
    from qiskit.circuit import Qubit
    from qiskit.quantum_info import Operator

    loose = QuantumCircuit([Qubit(), Qubit()], global_phase=0.25)
    loose.h(0)
    loose.cx(0, 1)
    loose.rz(0.4, 1)
    for times in (0, 1, 3):
        composed = QuantumCircuit(loose.qubits)
        for _ in range(times):
            composed.compose(loose, inplace=True)
        assert Operator(repeat(loose, times)) == Operator(composed)  # the global phase too
