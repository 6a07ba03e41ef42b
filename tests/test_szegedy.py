"""The Szegedy walk as written (thesis eqs. 6.6-6.8): its circuit equals an independent numpy model of the
equations, and its value is not the classical one (why it is compile-only)."""

import numpy as np
import pytest

from qrmc.cli import main
from qrmc.compile.circuit.assemble_szegedy import assemble_szegedy
from qrmc.compile.circuit.lower import lower
from qrmc.compile.scene.loader import load_scene
from qrmc.compile.walk.walk_model import build_walk
from qrmc.reference import exponential_probability
from support.sim import statevector
from support.szegedy_numpy import szegedy_state
from support.walk_numpy import probability_one

SCENE = """
name: sz4
size: [4, 4]
steps: 2
directions: compass4
walk: szegedy
materials:
  air:   {type: air}
  wall:  {type: lambertian, reflectance: 0.7}
  light: {type: lambertian, reflectance: 0.5, emission: 1.0}
  glass: {type: specular, reflectance: 0.9}
legend: {".": air, "w": wall, "L": light, "m": glass}
layers:
  - |
    wLLw
    w..m
    w..m
    wwww
"""


@pytest.fixture(scope="module")
def sz(tmp_path_factory):
    path = tmp_path_factory.mktemp("sz") / "sz4.yaml"
    path.write_text(SCENE)
    return build_walk(load_scene(str(path)))


def test_szegedy_circuit_matches_numpy_model_of_the_equations(sz):
    for k in (5, 6):
        px, ch = sz.pixels[k], k % 3
        o = assemble_szegedy(sz, px, ch)
        sv = statevector(lower(o))
        ref = szegedy_state(sz, px, ch, o.layout)
        assert np.max(np.abs(sv - ref)) < 1e-10, px.cell


def test_szegedy_value_is_not_the_classical_one(sz):
    gaps = []
    for px in (sz.pixels[1], sz.pixels[9]):  # the light's cell (1, 0) and an air cell (1, 2)
        o = assemble_szegedy(sz, px, 0)
        p = probability_one(szegedy_state(sz, px, 0, o.layout), o.objective)
        gaps.append(abs(p - exponential_probability(sz, px, 0)))
    assert min(gaps) > 0.1  # 0.5 against 0 and 0 against 0.125: the reflection C|b>|a> = 2 sqrt(P(b->a)) |phi_b> - |b>|a> is no transition


def test_szegedy_compiles_but_does_not_render(scene_file, tmp_path, capsys):
    scene = scene_file(SCENE + "pixels: {cells: [[1, 1]]}\n")
    assert main(["compile", scene, "-o", str(tmp_path / "q"), "--quiet", "--profile", "compact"]) == 0
    capsys.readouterr()
    assert main(["render", scene, "-o", str(tmp_path / "r"), "--quiet"]) == 2
    assert "compile-only" in capsys.readouterr().err
