"""`qrmc reference` and `qrmc render` on a small scene: files, images and the printed summary."""

import json
import os

import numpy as np
from click.testing import CliRunner
from PIL import Image

from conftest import scene_path
from qrmc.cli import cli
from qrmc.reference import exponential_lightmap
from qrmc.compile.scene.loader import load_scene
from qrmc.compile.walk.walk_model import build_walk


def test_reference_command_writes_the_exponential_map(tmp_path):
    out = tmp_path / "ref.npy"
    res = CliRunner().invoke(cli, ["reference", scene_path("tiny2d"), "-o", str(out), "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.output)
    values = np.load(out)
    expected = exponential_lightmap(build_walk(load_scene(scene_path("tiny2d"))))
    assert np.allclose(values, expected, equal_nan=True)
    assert np.allclose(np.array(doc["values"], float), expected, equal_nan=True)
    res = CliRunner().invoke(cli, ["reference", scene_path("tiny2d"), "--method", "montecarlo",
                                   "--samples", "4000", "-o", str(tmp_path / "mc.npy")])
    assert res.exit_code == 0, res.output
    mc = np.load(tmp_path / "mc.npy")
    assert np.nanmax(np.abs(mc - expected)) < 0.1


def test_render_produces_images_and_a_summary(tmp_path):
    out = tmp_path / "r"
    res = CliRunner().invoke(cli, ["render", scene_path("tiny2d"), "-o", str(out), "--epsilon", "0.01",
                                   "--workers", "1", "--quiet"])
    assert res.exit_code == 0, res.output
    for word in ("oracles", "qubits", "depth", "CX", "oracle calls", "wall time", "RMSE vs exponential",
                 "comparison"):
        assert word in res.output, word
    summary = json.load(open(out / "summary.json"))
    for key in ("lightmap", "interpolated", "reference", "comparison"):
        path = summary["images"][key]
        assert os.path.exists(path)
        with Image.open(path) as im:
            assert im.format == "PNG" and im.size[0] > 16
    err = summary["error_vs_reference"]["all"]["rmse"]
    assert err is not None and err < 0.05
    exact = summary["exact_quantum_vs_reference"]["all"]
    assert exact["rmse"] is not None and exact["max"] >= 0
