"""The consumer matrix: oracles of every shipped scene (scenes/*.yaml, found at collection) and Grover powers,
emitted for each target, run on every installed consumer of that target's family; Pr(objective = 1) within
1e-12 of the reference (Aer statevector of the qrmc circuit before emission).  Missing consumers skip
(pip install -e ".[consumers]"; the Braket SDK: ".[providers]", docs/providers.md).

Default suite: each scene's representative (its first non-empty oracle) in every class, on every native
consumer of the class (on the pure-Python ones too for tiny2d); a scene whose representative is larger than
LIGHT_QUBITS (room2d, glossy2d, the 3D scenes) is read there by one native consumer per class; and Grover
Q^1 A of tiny2d by the native consumers of each class.  Camera scenes' emulated oracles (what
`qrmc compile` writes for cornell3d and spheres3d) join as "<scene>/emulated": as other scenes, with
lamp3d's (the cheapest, 10 qubits) on every consumer as tiny2d's (their Grover powers under -m slow).

Under -m slow: every consumer of every class on every scene, quantum and emulated: the scene's sample (every
fifth pixel, the middle one, the representative) and Q^1 A, Q^2 A of its representative.  Made smaller where
it would take hours on a 2-core machine (slow_files), every (scene, class, consumer) still reading at least
one oracle and one Grover power: on HEAVY_SCENES (cornell3d's and spheres3d's quantum walks, 18-20 qubits,
up to 25,000 gates an oracle) the scene's cheapest walk oracle (fewest gates x 2^qubits) stands for the
representative, which one native consumer per class reads (test_representative_on_the_family); and the
readers that parse in Python (PYTHON_PARSERS: pyqasm, cirq, Braket's engine and SDK) read that one oracle
and its Q^1 A only."""

import functools
import glob
import math
import os

import numpy as np
import pytest

from conftest import SCENES
from support.consumers import FAMILIES, installed, module_of, probability_one

EXACT = 1e-12
SCENE_NAMES = sorted(os.path.splitext(os.path.basename(p))[0] for p in glob.glob(os.path.join(SCENES, "*.yaml")))
# a camera scene's emulated oracles (--evaluation emulated; cornell3d's and spheres3d's by default) are other
# circuits than its quantum walk: they join as "<scene>/emulated"
EMULATED = "/emulated"


def _camera_scenes():
    from qrmc.compile.scene.loader import load_scene
    return sorted(s for s in SCENE_NAMES if load_scene(os.path.join(SCENES, f"{s}.yaml")).pixels.kind == "camera")


EMULATED_NAMES = [s + EMULATED for s in _camera_scenes()]
# the compact profile is OpenQASM 3 with ctrl(n) @ modifiers: readers that take them (docs/providers.md)
PROFILE_FAMILY = {("portable", t): FAMILIES[t] for t in FAMILIES}
PROFILE_FAMILY[("compact", "openqasm")] = ("qiskit-qasm3-import", "aer", "mqt-core")
# readers that parse with a full-LL ANTLR or ply grammar in Python (3-8 s on a tiny2d oracle, minutes on a
# Grover file): in the default suite they read FAST_SCENE's representative only
SLOW_READERS = {"pyqasm", "cirq", "braket-sdk"}
FAST_SCENE = "tiny2d"  # "a 4x4 room for fast tests"
# the emulated class's cheap representative (lamp3d's two steps: 10 qubits, ~110 gates), read by every consumer
FAST_EMULATED = "lamp3d" + EMULATED if "lamp3d" + EMULATED in EMULATED_NAMES else next(iter(EMULATED_NAMES), None)
# representatives up to this many qubits (tiny2d's are 10-12) are read by every consumer in the default suite
LIGHT_QUBITS = 12
# one native reader per class reads a heavy scene's representative in the default suite
LEAD = {("portable", "openqasm"): "qiskit-rust", ("compact", "openqasm"): "mqt-core",
        ("portable", "braket"): "braket-local", ("portable", "qasm2"): "qiskit-qasm2"}


@functools.lru_cache(maxsize=None)
def model(scene):
    from qrmc.compile.scene.loader import load_scene
    from qrmc.compile.walk.walk_model import build_walk
    return build_walk(load_scene(os.path.join(SCENES, f"{scene.removesuffix(EMULATED)}.yaml")))


@functools.lru_cache(maxsize=None)
def camera_plan(scene):
    from qrmc.compile.camera_output import CameraPlan
    return CameraPlan(model(scene), None, "emulated")


@functools.lru_cache(maxsize=None)
def oracle_circuit(scene, index, channel):
    """The compiler's own circuit for one pixel (same passes and lowering as qrmc compile; an emulated
    oracle, as compile_scene builds it, has no passes)."""
    from qrmc.compile.circuit.lower import lower
    from qrmc.compile.circuit.walks import assemble_walk
    from qrmc.compile.passes import PASSES, PassManager
    m = model(scene)
    if scene.endswith(EMULATED):
        oracle = camera_plan(scene).oracle(m.pixels[index], channel)
    else:
        oracle = PassManager(PASSES).run(assemble_walk(m, m.pixels[index], channel))
    return lower(oracle), oracle.objective


def reference(qc, objective):
    from qiskit import transpile
    from qiskit_aer import AerSimulator
    sim = AerSimulator(method="statevector", max_parallel_threads=1)
    qc = transpile(qc.copy(), sim, optimization_level=0)
    qc.save_probabilities()
    probs = np.asarray(sim.run(qc).result().data()["probabilities"])
    idx = np.arange(len(probs))
    return float(probs[(idx >> objective) & 1 == 1].sum())


@functools.lru_cache(maxsize=None)
def first_nontrivial(scene):
    return next(i for i in range(len(model(scene).pixels)) if oracle_circuit(scene, i, 0)[0].size())


def sample(scene):
    """(pixel index, channel) under -m slow: every fifth pixel (channels rotating), the middle pixel (green;
    may be trivially zero) and the representative (red)."""
    n = len(model(scene).pixels)
    picks = [(i, i % 3) for i in range(0, n, 5)] + [(n // 2, 1), (first_nontrivial(scene), 0)]
    return list(dict.fromkeys(picks))


@functools.lru_cache(maxsize=64)
def circuit(scene, index, channel, k=None):
    """The oracle, or its Grover power Q^k A, before emission."""
    from qrmc.run.grover import grover_power
    qc, objective = oracle_circuit(scene, index, channel)
    return (grover_power(qc, objective, k) if k is not None else qc), objective


@functools.lru_cache(maxsize=None)  # the same circuit is the reference of every class and consumer
def expected(scene, index, channel, k=None):
    return reference(*circuit(scene, index, channel, k))


@functools.lru_cache(maxsize=512)  # every consumer of a class reads the same files: transpile them once
def emitted(scene, index, channel, profile, target, k=None):
    from qrmc.qasm import emit_qasm, for_profile
    qc, objective = circuit(scene, index, channel, k)
    return emit_qasm(for_profile(qc, profile), target=target, measure=objective), qc, objective


def check(profile, target, consumer, files):
    """files: (scene, pixel index, channel, k or None), each emitted in the class and run on the consumer."""
    for scene, index, channel, k in files:
        text, _, objective = emitted(scene, index, channel, profile, target, k)
        want = expected(scene, index, channel, k)
        got = probability_one(consumer, text, objective, target)
        assert abs(got - want) < EXACT, (consumer, target, profile, scene, index, channel, k, got, want)


def default_readers(profile, target, scene):
    """The installed consumers that read the scene's representative in the default suite."""
    readers = PROFILE_FAMILY[(profile, target)]
    if scene in (FAST_SCENE, FAST_EMULATED):
        return [c for c in readers if installed(c)]
    readers = [c for c in readers if c not in SLOW_READERS]
    if oracle_circuit(scene, first_nontrivial(scene), 0)[0].num_qubits > LIGHT_QUBITS:
        readers = [LEAD[(profile, target)]]
    return [c for c in readers if installed(c)]


# the 3D scenes' quantum walks (cornell3d, spheres3d: 18-20 qubits, 1,000-25,000 gates an oracle): one
# representative takes 0.5-4 minutes per consumer (Qiskit's Statevector 35 ms a gate at 20 qubits), so they
# run under -m slow only, and there on a smaller sample (slow_files); lamp3d stands for 3D in the default suite
HEAVY_SCENES = {"cornell3d", "spheres3d"}


@functools.lru_cache(maxsize=None)
def cheapest_walk(scene):
    """(pixel index, channel) of the scene's walk oracle (non-empty, more than LIGHT_QUBITS qubits) with the
    least dense-simulation work, gates x 2^qubits: 1,157 gates on 18 qubits in cornell3d and spheres3d,
    against representatives of 7,034 and 10,762 gates on 20.  The width bound leaves out spheres3d's 3- and
    4-qubit oracles (a camera ray that meets the light at once: an H or two and one Toffoli, no walk).  Built
    uncached: a heavy scene has hundreds of oracles."""
    m = model(scene)
    costs = []
    for i in range(len(m.pixels)):
        for c in range(3):
            qc, _ = oracle_circuit.__wrapped__(scene, i, c)
            if qc.size() and qc.num_qubits > LIGHT_QUBITS:
                costs.append((qc.size() << qc.num_qubits, i, c))
    return min(costs)[1:]


# readers that parse in Python at 5-15 ms a line here (pyqasm and cirq as above, Braket's ANTLR interpreter
# under its engine and its SDK): 50-500 s per scene's sample and 1-3 minutes per Q^2 A under the load of this
# shared 2-core machine, hours for the suite, so under -m slow they read one oracle per scene and its Q^1 A
PYTHON_PARSERS = SLOW_READERS | {"braket-local"}


def slow_files(scene, consumer):
    """(pixel index, channel) of the oracles `consumer` reads under -m slow: the sample, except on HEAVY_SCENES
    (every fifth pixel is 16 non-empty files of up to 25,000 gates on 20 qubits there: 0.5-4 minutes each on a
    pure-Python simulator or reader), where every consumer reads the scene's cheapest walk oracle (its
    representative, 7,000-11,000 gates, is read by one native consumer per class in
    test_representative_on_the_family), and for PYTHON_PARSERS, which read the representative only."""
    return [one_oracle(scene)] if scene in HEAVY_SCENES or consumer in PYTHON_PARSERS else sample(scene)


def one_oracle(scene):
    """(pixel index, channel) of the oracle that stands for the scene where one is read under -m slow, and
    whose Grover powers are run: the representative (HEAVY_SCENES: the cheapest walk oracle)."""
    return cheapest_walk(scene) if scene in HEAVY_SCENES else (first_nontrivial(scene), 0)


def slow_powers(consumer):
    return (1,) if consumer in PYTHON_PARSERS else (1, 2)


def scene_params():
    return [pytest.param(s, marks=pytest.mark.slow) if s in HEAVY_SCENES else s for s in SCENE_NAMES] + EMULATED_NAMES


@pytest.mark.parametrize("scene", scene_params())
@pytest.mark.parametrize("profile,target", list(PROFILE_FAMILY))
def test_representative_on_the_family(profile, target, scene):
    readers = default_readers(profile, target, scene)
    if not readers:
        pytest.skip("no consumer of this family installed")
    for consumer in readers:
        check(profile, target, consumer, [(scene, first_nontrivial(scene), 0, None)])


def slow_cases():
    return [pytest.param(profile, target, consumer, scene, id=f"{profile}-{target}-{consumer}-{scene}")
            for (profile, target), consumers in PROFILE_FAMILY.items()
            for consumer in consumers for scene in SCENE_NAMES + EMULATED_NAMES]


@pytest.mark.slow
@pytest.mark.parametrize("profile,target,consumer,scene", slow_cases())
def test_oracles_on_every_consumer_of_the_family(profile, target, consumer, scene):
    pytest.importorskip(module_of(consumer))
    check(profile, target, consumer, [(scene, i, c, None) for i, c in slow_files(scene, consumer)])


def grover_files(scene, powers, index=None, channel=0):
    """Q^k A of the scene's representative (or of the oracle given), after checking that qrmc's Q^k A gives
    sin^2((2k+1) theta) with sin^2 theta the oracle's Pr(1)."""
    index = first_nontrivial(scene) if index is None else index
    theta = math.asin(math.sqrt(expected(scene, index, channel)))
    for k in powers:
        assert abs(expected(scene, index, channel, k) - math.sin((2 * k + 1) * theta) ** 2) < 1e-9
    return [(scene, index, channel, k) for k in powers]


@pytest.mark.parametrize("profile,target", list(PROFILE_FAMILY))
def test_grover_power_on_the_native_consumers(profile, target):
    """Q^1 A of tiny2d's representative on every installed consumer of the class but the pure-Python ones
    (emulated oracles' Grover powers: -m slow; Q^k A is built the same way for every oracle)."""
    readers = [c for c in PROFILE_FAMILY[(profile, target)] if c not in SLOW_READERS and installed(c)]
    if not readers:
        pytest.skip("no consumer of this family installed")
    files = grover_files(FAST_SCENE, (1,))
    for consumer in readers:
        check(profile, target, consumer, files)


# mqt-ddsim on the portable (u3/cx) Q^2 A of the emulated camera oracles: off by 3.4e-12 (cornell3d; Q^1 A
# 3.8e-13), where Qiskit, Aer, pyqasm, cirq and pytket read the same files within 1e-12 and mqt-core reads
# the compact Q^2 A within 1.8e-15: the decision diagrams' rounding over the longer gate list
# (docs/providers.md).  Strict: these cells fail if mqt-core ever reads them within 1e-12.
DD_ROUNDING = {("portable", t, "mqt-core", s + EMULATED) for t in ("openqasm", "qasm2") for s in HEAVY_SCENES}


def grover_cases():
    return [pytest.param(p, t, c, s, marks=pytest.mark.xfail(strict=True, reason="mqt-ddsim rounding, 3.4e-12"))
            if (p, t, c, s) in DD_ROUNDING else pytest.param(p, t, c, s)
            for (p, t), cs in PROFILE_FAMILY.items() for c in cs for s in SCENE_NAMES + EMULATED_NAMES]


@pytest.mark.slow
@pytest.mark.parametrize("profile,target,consumer,scene", grover_cases())
def test_grover_powers_on_every_consumer_of_the_family(profile, target, consumer, scene):
    """Q^1 A, Q^2 A (PYTHON_PARSERS: Q^1 A) of the scene's one_oracle."""
    pytest.importorskip(module_of(consumer))
    check(profile, target, consumer, grover_files(scene, slow_powers(consumer), *one_oracle(scene)))


@pytest.mark.parametrize("target", list(FAMILIES))
def test_an_idle_qubit_below_the_objective_keeps_its_index(target):
    """Braket's engine and SDK drop idle qubits from results; each consumer must still read q[2]."""
    from qiskit import QuantumCircuit
    from qrmc.qasm import emit_qasm
    qc = QuantumCircuit(3)
    qc.u(1.0, 0, 0, 0)
    qc.cx(0, 2)  # q[1] idle
    text = emit_qasm(qc, target=target, measure=2)
    readers = [c for c in FAMILIES[target] if installed(c)]
    if not readers:
        pytest.skip("no consumer of this family installed")
    for consumer in readers:
        assert abs(probability_one(consumer, text, 2, target) - math.sin(0.5) ** 2) < EXACT, consumer


@pytest.mark.parametrize("target", list(FAMILIES))
def test_pyqasm_reads_the_identical_ast(target):
    """The pyqasm consumer hands pyqasm the AST of qrmc's SLL parse (minutes faster than pyqasm.loads(str)'s
    full-LL openqasm3.parse); pyqasm must unroll it to exactly what it unrolls from the text itself."""
    pyqasm = pytest.importorskip("pyqasm")
    from qiskit import QuantumCircuit
    from qrmc.qasm import emit_qasm
    from qrmc.qasm.reader import parse_program
    from support.consumers import strip_measure
    qc = QuantumCircuit(3)
    qc.u(1.0, -2.5e-7, 3.0, 0)
    qc.cx(0, 2)
    qc.u(0.25, 0.5, -1.5, 1)
    qc.cx(1, 0)
    text = strip_measure(emit_qasm(qc, target=target, measure=2))
    outs = []
    for source in (text, parse_program(text)):
        module = pyqasm.loads(source)
        module.unroll()
        outs.append(pyqasm.dumps(module))
    assert outs[0] == outs[1]
    assert "cx q[1], q[0];" in outs[0]  # pyqasm writes cnot as cx
