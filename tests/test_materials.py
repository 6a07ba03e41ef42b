"""Discretized BRDFs against hand-computed matrices, their reciprocity and energy checks, and bad
materials refused with exit 2 naming the field."""

import math

import numpy as np
import pytest

from conftest import scene_path
from qrmc.cli import main
from qrmc.compile.scene.loader import load_scene
from qrmc.compile.walk.directions import DirectionTable, builtin_vectors
from qrmc.compile.walk.materials import lambertian_coin, specular_coin
from qrmc.compile.walk.scattering import (ScatterError, check_reciprocity, cosine_lambertian,
                                          phong_glossy)
from qrmc.compile.walk.walk_model import build_walk
from qrmc.reference.transitions import transition_probabilities

R2 = math.sqrt(2)
UP = np.array([0.0, -1.0])  # a floor's normal; compass8: 5 (-1,-1), 6 (0,-1), 7 (1,-1) go out


def compass8():
    return DirectionTable(name="compass8", vectors=builtin_vectors("compass8")[1], fraction_bits=0)


def test_cosine_lambertian_by_hand():
    p = cosine_lambertian(compass8(), UP)
    z = 1 + R2  # cos o summed over the outgoing 5, 6, 7: 1/sqrt2 + 1 + 1/sqrt2
    for i in (1, 2, 3):  # incoming: travelling down the page
        assert p[:, i] == pytest.approx([0, 0, 0, 0, 0, 1 / R2 / z, 1 / z, 1 / R2 / z], abs=1e-15)
    for i in (0, 4, 5, 6, 7):  # below the surface or parallel: passed through
        assert p[:, i] == pytest.approx(np.eye(8)[i])
    check_reciprocity(compass8(), UP, p)


def test_phong_glossy_by_hand():
    p = phong_glossy(compass8(), UP, 2.0)
    # straight down (2): mirror (0,-1); lobe (u_o . r)^2 cos o = 1 at 6, (1/2)(1/sqrt2) at 5 and 7
    k = 1 + 2 * 0.5 / R2
    assert p[:, 2] == pytest.approx([0, 0, 0, 0, 0, 0.5 / R2 / k, 1 / k, 0.5 / R2 / k], abs=1e-15)
    # diagonal (1, (1,1)): mirror (1,-1)/sqrt2; 7: 1 * (1/sqrt2), 6: (1/2) * 1, 5: perpendicular, 0
    assert p[:, 1] == pytest.approx([0, 0, 0, 0, 0, 0, 0.5 / k, 1 / R2 / k], abs=1e-15)
    assert p[:, 3] == pytest.approx([0, 0, 0, 0, 0, 1 / R2 / k, 0.5 / k, 0], abs=1e-15)
    assert p.sum(axis=0).max() == pytest.approx(1.0)  # one scale: the fullest column sums to 1
    assert p[:, 1].sum() < 1  # the rest of a diagonal column is absorbed
    check_reciprocity(compass8(), UP, p)


def test_reciprocity_check_catches_a_column_normalised_lobe():
    p = phong_glossy(compass8(), UP, 2.0)
    q = p / p.sum(axis=0, keepdims=True)  # per-column normalisation breaks reciprocity
    with pytest.raises(ScatterError, match="not reciprocal"):
        check_reciprocity(compass8(), UP, q)


def test_uniform_lambertian_is_not_reciprocal_in_the_brdf_sense():
    """The thesis' equal-spread coin has f = p / cos o proportional to 1 / cos o (docs/scene-format.md)."""
    p = np.abs(lambertian_coin(compass8(), UP)) ** 2
    with pytest.raises(ScatterError, match="not reciprocal"):
        check_reciprocity(compass8(), UP, p)


def test_transitions_of_todays_coins_are_the_squared_coins():
    m = build_walk(load_scene(scene_path("mirror2d")))
    probs = transition_probabilities(m)
    for k, coin in enumerate(m.coins):
        assert np.max(np.abs(probs[k + 1] - np.abs(coin) ** 2)) < 1e-15
    table = m.table
    n = table.unit[m.normals[(3, 1)]]
    assert np.array_equal(probs[m.coin_of[3, 1] + 1], np.abs(specular_coin(table, n)) ** 2)


SCENE = """
size: [4, 4]
steps: 2
directions: compass4
walk: history
materials:
  air:  {{type: air}}
  wall: {{type: lambertian, reflectance: 0.7, emission: 1}}
  tab:  {{type: tabulated, reflectance: 0.9, matrix: {matrix}}}
legend: {{".": air, "w": wall, "t": tab}}
layers:
  - |
    wwww
    w..w
    w..w
    wttw
"""
GOOD = "[[1, 0, 0, 0], [0, 0, 0, 0.6], [0, 0, 1, 0], [0, 0, 0, 1]]"


def run_compile(scene_file, tmp_path, matrix, capsys, extra=()):
    path = scene_file(SCENE.format(matrix=matrix))
    code = main(["compile", path, "-o", str(tmp_path / "out"), "--quiet", *extra])
    return code, capsys.readouterr().err


def test_good_tabulated_compiles(scene_file, tmp_path, capsys):
    code, err = run_compile(scene_file, tmp_path, GOOD, capsys)
    assert code == 0, err


@pytest.mark.parametrize("matrix,message", [
    ("[[1, 0, 0, 0], [0, 0, 0, -0.1], [0, 0, 1, 0], [0, 0, 0, 1]]", "row 1 entry 3: a probability must be >= 0"),
    ("[[1, 0, 0, 0], [0, 0, 0.5, 0.6], [0, 0, 1, 0], [0, 0, 0, 1]]", "row 1 sums to 1.1 > 1"),
    ("[[1, 0, 0, 0], [0, 0, 0, 0.6], [0, 0, 1, 0]]", "expected 4 rows"),
    ("[[1, 0, 0, 0], [0, 0, 0.6], [0, 0, 1, 0], [0, 0, 0, 1]]", "row 1 has 3 entries, expected 4"),
])
def test_bad_tabulated_matrix_is_refused_with_its_line(scene_file, tmp_path, capsys, matrix, message):
    code, err = run_compile(scene_file, tmp_path, matrix, capsys)
    assert code == 2
    assert "materials.tab.matrix" in err and ":9:" in err and message in err, err
    assert not (tmp_path / "out").exists()


def test_non_reciprocal_table_is_refused(scene_file, tmp_path, capsys):
    # compass8 floor: p(7|1) = 0.5 but the reversed path p(5|3) = 0.1
    rows = np.eye(8)
    rows[1] = 0
    rows[1, 7] = 0.5
    rows[3] = 0
    rows[3, 5] = 0.1
    rows[2] = 0
    rows[2, 6] = 1
    text = SCENE.replace("compass4", "compass8").format(matrix=rows.tolist())
    code = main(["compile", scene_file(text), "-o", str(tmp_path / "out"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and "materials.tab.matrix" in err and "not reciprocal" in err, err


def test_coined_walk_refuses_coinless_materials(scene_file, tmp_path, capsys):
    code, err = run_compile(scene_file, tmp_path, GOOD, capsys, extra=("--walk", "coined"))
    assert code == 2 and "materials.tab" in err and "walk: history" in err, err


@pytest.mark.parametrize("spec,message", [
    ("{type: glossy, reflectance: 1}", "needs 'exponent'"),
    ("{type: glossy, reflectance: 1, exponent: -1}", "expected an exponent"),
    ("{type: lambertian, reflectance: 1, lobe: phong}", "expected lobe uniform or cosine"),
    ("{type: specular, reflectance: 1, exponent: 3}", "'exponent' is an option of glossy materials"),
])
def test_bad_material_options(scene_file, tmp_path, capsys, spec, message):
    text = SCENE.replace("{{type: tabulated, reflectance: 0.9, matrix: {matrix}}}", spec.replace("{", "{{")
                         .replace("}", "}}")).format()
    code = main(["compile", scene_file(text), "-o", str(tmp_path / "out"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and "materials.tab" in err and message in err, err


def test_unknown_walk_key_is_refused(scene_file):
    from qrmc.errors import InputError

    path = scene_file(SCENE.format(matrix=GOOD).replace("walk: history", "walk: quantum"))
    with pytest.raises(InputError) as err:
        load_scene(path)
    assert err.value.field == "walk" and err.value.line == 5 and "coined, history, szegedy" in str(err.value)
