"""The consumer matrix: oracles of every shipped scene and Grover powers, emitted for each target, run on
every installed consumer of that target's family; Pr(objective = 1) within 1e-12 of the reference (Aer
statevector of the qrmc circuit before emission).  Missing consumers skip (pip install -e ".[consumers]")."""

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
# the compact profile is OpenQASM 3 with ctrl(n) @ modifiers: readers that take them (docs/providers.md)
PROFILE_FAMILY = {("portable", t): FAMILIES[t] for t in FAMILIES}
PROFILE_FAMILY[("compact", "openqasm")] = ("qiskit-qasm3-import", "aer", "mqt-core")


@functools.lru_cache(maxsize=None)
def model(scene):
    from qrmc.compile.scene.loader import load_scene
    from qrmc.compile.walk.walk_model import build_walk
    return build_walk(load_scene(os.path.join(SCENES, f"{scene}.yaml")))


@functools.lru_cache(maxsize=None)
def oracle_circuit(scene, index, channel):
    """The compiler's own circuit for one pixel (same passes and lowering as qrmc compile)."""
    from qrmc.compile.circuit.lower import lower
    from qrmc.compile.circuit.walks import assemble_walk
    from qrmc.compile.passes import PASSES, PassManager
    m = model(scene)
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


HEAVY_SCENES = {"room2d"}
SLOW_READERS = {"pyqasm", "cirq"}  # pure-Python unrollers: a minute on a large oracle


def first_nontrivial(scene):
    return next(i for i in range(len(model(scene).pixels)) if oracle_circuit(scene, i, 0)[0].size())


def sample(scene, slow, consumer=None):
    """(pixel index, channel): the first pixel with a non-empty oracle (red), and the middle pixel (green;
    may be trivially zero) but not for slow readers; every fifth pixel under -m slow, channels rotating."""
    n = len(model(scene).pixels)
    if slow:
        return [(i, i % 3) for i in range(0, n, 5)]
    picks = [(first_nontrivial(scene), 0)]
    return picks if consumer in SLOW_READERS else picks + [(n // 2, 1)]


def emitted(scene, index, channel, profile, target, k=None):
    from qrmc.qasm import emit_qasm, for_profile
    from qrmc.run.grover import grover_power
    qc, objective = oracle_circuit(scene, index, channel)
    if k is not None:
        qc = grover_power(qc, objective, k)
    return emit_qasm(for_profile(qc, profile), target=target, measure=objective), qc, objective


def cases(slow):
    out = []
    for (profile, target), consumers in PROFILE_FAMILY.items():
        for consumer in consumers:
            for scene in SCENE_NAMES:
                # the default suite reads the small scenes' files; room2d's (17 qubits, 681 CX) under -m slow
                marks = [pytest.mark.slow] if slow or scene in HEAVY_SCENES else []
                out.append(pytest.param(profile, target, consumer, scene, slow, marks=marks,
                                        id=f"{profile}-{target}-{consumer}-{scene}{'-all' if slow else ''}"))
    return out


def check(profile, target, consumer, items):
    pytest.importorskip(module_of(consumer))
    for text, qc, objective in items:
        expected = reference(qc, objective)
        got = probability_one(consumer, text, objective, target)
        assert abs(got - expected) < EXACT, (consumer, target, profile, got, expected)


@pytest.mark.parametrize("profile,target,consumer,scene,slow", cases(False) + cases(True))
def test_oracles_on_every_consumer_of_the_family(profile, target, consumer, scene, slow):
    check(profile, target, consumer,
          [emitted(scene, i, c, profile, target) for i, c in sample(scene, slow, consumer)])


@pytest.mark.parametrize("profile,target", list(PROFILE_FAMILY))
def test_grover_powers_on_every_consumer_of_the_family(profile, target):
    """Q^k A of tiny2d's smallest non-trivial oracle, k = 1, 2: sin^2((2k+1) theta) on every consumer."""
    index = first_nontrivial("tiny2d")
    a = reference(*oracle_circuit("tiny2d", index, 0))
    theta = math.asin(math.sqrt(a))
    items = [emitted("tiny2d", index, 0, profile, target, k=k) for k in (1, 2)]
    for k, (_, qc, objective) in zip((1, 2), items):
        assert abs(reference(qc, objective) - math.sin((2 * k + 1) * theta) ** 2) < 1e-9
    ran = 0
    for consumer in PROFILE_FAMILY[(profile, target)]:
        if installed(consumer):
            check(profile, target, consumer, items)
            ran += 1
    if not ran:
        pytest.skip("no consumer of this family installed")
