"""`qrmc render --walk history` carries the walk into the compiled files and prints an exact value equal to
the reference's."""

import json

import pytest
from click.testing import CliRunner

from conftest import scene_path
from qrmc.cli import cli


def cells_scene(scene_file, name, cells):
    text = open(scene_path(name)).read()
    return scene_file(text + f"pixels: {{cells: {cells}}}\n", name=f"{name}_cells.yaml")


def render_history(scene, out):
    res = CliRunner().invoke(cli, ["render", scene, "-o", str(out), "--walk", "history", "--workers", "1",
                                   "--epsilon", "0.02", "--quiet"])
    assert res.exit_code == 0, res.output
    return res.output, json.load(open(out / "summary.json")), json.load(open(out / "qasm" / "manifest.json"))


def test_render_history_walk_exact_value_is_the_reference(scene_file, tmp_path):
    text, doc, manifest = render_history(cells_scene(scene_file, "tiny2d", "[[1, 1], [2, 2]]"), tmp_path / "h")
    assert "(history walk)" in text and "exact quantum value vs reference" in text
    assert doc["walk"] == "history" and manifest["scene"]["walk"] == "history"
    assert doc["exact_quantum_vs_reference"]["all"]["max"] <= 1e-9
    assert all("dir1" in f["registers"] and "dir" not in f["registers"] for f in manifest["files"])


@pytest.mark.slow
def test_render_mirror2d_history_walk(scene_file, tmp_path):
    # the cells where the coined walk's green/blue values interfere (docs/accuracy.md)
    text, doc, _ = render_history(cells_scene(scene_file, "mirror2d", "[[1, 1], [2, 1], [1, 2], [2, 2]]"),
                                  tmp_path / "m")
    assert doc["exact_quantum_vs_reference"]["all"]["max"] <= 1e-9
