"""The compiled oracles' exact quantum values equal the exponential classical reference.

Pr(out = 1) of every oracle from an Aer statevector, times value_scale, against qrmc/reference/exponential.py
(the exact expectation over every branch of the classical walk: an independent model of the same
discretization).  tiny2d and room2d agree to rounding; mirror2d differs by design (paths through the mirror
interfere, docs/accuracy.md) and is held to its known bound.  The circuits are compiled in memory (scene ->
walk -> assemble -> passes -> lower); one tiny2d pixel also goes through `qrmc compile` and the QASM reader.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

from conftest import scene_path
from qrmc.compile.circuit.assemble import assemble
from qrmc.compile.circuit.lower import lower
from qrmc.compile.passes import PASSES, PassManager
from qrmc.compile.scene.loader import load_scene
from qrmc.compile.walk.walk_model import build_walk
from qrmc.reference.exponential import exponential_lightmap
from qrmc.run.simulators import AerSimulatorBackend


@pytest.fixture(scope="module")
def sim():
    return AerSimulatorBackend()


def quantum_map(name: str, sim, every: int = 1):
    """Exact quantum light map (NaN where not computed) and the reference; `every`: every n-th pixel only."""
    model = build_walk(load_scene(scene_path(name)))
    manager = PassManager(PASSES)
    out = np.full(tuple(model.scene.size) + (3,), np.nan)
    for pixel in model.pixels[::every]:
        for c in range(3):
            oracle = manager.run(assemble(model, pixel, c))
            a = 0.0 if oracle.facts.trivially_zero else sim.probability(sim.prepare(lower(oracle)), oracle.objective)
            out[tuple(pixel.cell) + (c,)] = model.steps * model.emission_scale * a
    return out, exponential_lightmap(model)


def _compare(quantum, reference, every=1):
    if every == 1:
        assert np.array_equal(np.isnan(quantum), np.isnan(reference))  # same pixels skipped
    ok = ~np.isnan(quantum)
    assert not np.isnan(reference[ok]).any()
    assert ok.sum() > 0 and np.nanmax(reference[ok]) > 0.05  # a real light map, not all zeros
    return np.abs(quantum[ok] - reference[ok])


@pytest.mark.parametrize("name, every", [("tiny2d", 1), ("room2d", 7)])
def test_exact_quantum_value_equals_the_reference(name, every, sim):
    """room2d: every 7th pixel here (3 air and 6 surface cells, 27 oracles); all 189 oracles under -m slow."""
    quantum, reference = quantum_map(name, sim, every)
    diff = _compare(quantum, reference, every)
    assert diff.max() <= 1e-12, diff.max()


@pytest.mark.slow
def test_room2d_every_oracle_equals_the_reference(sim):
    quantum, reference = quantum_map("room2d", sim)
    diff = _compare(quantum, reference)
    assert diff.max() <= 1e-12, diff.max()


def test_mirror2d_differs_within_its_known_bound(sim):
    quantum, reference = quantum_map("mirror2d", sim)
    diff = np.abs(quantum - reference)
    _compare(quantum, reference)
    # docs/accuracy.md: red agrees to rounding; green and blue interfere, max |diff| 9.7e-4 and 1.3e-3
    assert np.nanmax(diff[..., 0]) <= 1e-12
    assert 1e-4 < np.nanmax(diff[..., 1:]) <= 1.5e-3


def test_one_pixel_through_the_qasm_files(tmp_path, sim):
    from qrmc.compile.compiler import compile_scene
    from qrmc.run.oracle_files import load_oracle, read_oracles
    scene = tmp_path / "tiny2d.yaml"
    scene.write_text(open(scene_path("tiny2d")).read() + "pixels: {cells: [[1, 2]]}\n")
    compile_scene(str(scene), str(tmp_path / "q"), profile="compact")
    _, entries = read_oracles(str(tmp_path / "q"))
    reference = exponential_lightmap(build_walk(load_scene(scene_path("tiny2d"))))
    assert len(entries) == 3
    for e in entries:
        value = e.value_scale * sim.probability(sim.prepare(load_oracle(e)), e.objective)
        expected = reference[tuple(e.pixel) + ("rgb".index(e.channel),)]
        assert expected > 0.01 and abs(value - expected) <= 1e-12, (e.file, value, expected)
