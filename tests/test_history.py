"""The history walk: its lowered circuit equals an independent numpy statevector, and its exact Pr(out = 1)
equals the exponential classical reference of the same discretization for every material."""

import numpy as np
import pytest

from conftest import scene_path
from qrmc.compile.circuit.assemble_history import assemble_history
from qrmc.compile.circuit.lower import lower
from qrmc.compile.passes import optimize
from qrmc.compile.scene.loader import load_scene
from qrmc.compile.walk.walk_model import build_walk
from qrmc.reference import exponential_probability
from support.history_numpy import history_state
from support.sim import statevector
from support.walk_numpy import probability_one

EXACT = 1e-12
REFERENCE = 1e-9

TABULATED = """
name: tab2d
size: [4, 4]
steps: 2
directions: compass4
walk: history
materials:
  air:   {type: air}
  wall:  {type: lambertian, reflectance: 0.7}
  light: {type: lambertian, reflectance: 0.5, emission: 1.0}
  tab:   {type: tabulated, reflectance: 0.9, matrix: {file: brdf.yaml}}
legend: {".": air, "w": wall, "L": light, "t": tab}
layers:
  - |
    wLLw
    w..w
    w..w
    wttw
"""
# compass4: 0 (1,0), 1 (0,1), 2 (-1,0), 3 (0,-1).  The floor's normal is (0,-1): direction 1 comes in,
# 3 goes out, 0 and 2 are parallel.  Row 1: p(3|1) = 0.6, the rest (0.4) is absorbed.
BRDF = "[[1, 0, 0, 0], [0, 0, 0, 0.6], [0, 0, 1, 0], [0, 0, 0, 1]]\n"


def model(name):
    return build_walk(load_scene(scene_path(name)))


def exact_probability(oracle):
    return probability_one(statevector(lower(oracle)), oracle.objective) if oracle.ops else 0.0


def check_against_reference(m, every=1):
    worst = 0.0
    for k, px in enumerate(m.pixels[::every]):
        ch = k % 3
        p = exact_probability(optimize(assemble_history(m, px, ch)))
        worst = max(worst, abs(p - exponential_probability(m, px, ch)))
    return worst


@pytest.fixture(scope="module")
def tabulated(tmp_path_factory):
    d = tmp_path_factory.mktemp("tab")
    (d / "brdf.yaml").write_text(BRDF)
    (d / "tab2d.yaml").write_text(TABULATED)
    return build_walk(load_scene(str(d / "tab2d.yaml")))


@pytest.mark.parametrize("name,picks", [("tiny2d", (2, 5, 9)), ("glossy2d", (6, 13))])
def test_unoptimized_history_oracle_matches_numpy_model(name, picks):
    m = model(name)
    for k in picks:
        px, ch = m.pixels[k], k % 3
        o = assemble_history(m, px, ch)
        sv = statevector(lower(o))
        assert np.max(np.abs(sv - history_state(m, px, ch, o.layout))) < EXACT, (px.cell, ch)


def test_tabulated_history_oracle_matches_numpy_model(tabulated):
    for k in (5, 9):
        px, ch = tabulated.pixels[k], k % 3
        o = assemble_history(tabulated, px, ch)
        assert "ab1" in o.layout  # the tabulated row absorbs
        sv = statevector(lower(o))
        assert np.max(np.abs(sv - history_state(tabulated, px, ch, o.layout))) < EXACT


def test_numpy_history_model_is_the_classical_expectation():
    """The model itself (no circuit) on mirror2d, where the coined walk interferes by 1.3e-3."""
    m = model("mirror2d")
    for k in (5,):
        px = m.pixels[k]
        o = assemble_history(m, px, 1)
        p = probability_one(history_state(m, px, 1, o.layout), o.objective)
        assert abs(p - exponential_probability(m, px, 1)) < REFERENCE


@pytest.mark.parametrize("name", ["tiny2d", "glossy2d"])
def test_history_walk_equals_exponential_reference(name):
    assert check_against_reference(model(name)) < REFERENCE


def test_tabulated_history_walk_equals_exponential_reference(tabulated):
    assert check_against_reference(tabulated) < REFERENCE


@pytest.mark.slow
def test_history_walk_equals_exponential_reference_on_mirror2d():
    assert check_against_reference(model("mirror2d")) < REFERENCE


@pytest.mark.slow
def test_history_walk_on_room2d_pixels():
    assert check_against_reference(model("room2d"), every=13) < REFERENCE
