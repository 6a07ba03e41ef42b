"""The fast compile path (scene tables, reachable-only coin covers, reachability memo, shared circuits,
process pool) writes the same files as the plain per-oracle path, and the walk check looks only at
states a walker can be in (issue 10's 8x8x8 box compiles; open boundaries are refused everywhere)."""

import json
import os
import textwrap

import numpy as np
import pytest
from click.testing import CliRunner

from conftest import scene_path
from qrmc.cli import cli
from qrmc.compile.circuit.assemble import assemble, scene_circuit_data, voxel_point
from qrmc.compile.circuit.lower import lower
from qrmc.compile.compiler import compile_scene
from qrmc.compile.emission import file_header
from qrmc.compile.passes import optimize
from qrmc.compile.scene.loader import load_scene
from qrmc.compile.validate import check_walks
from qrmc.compile.walk.walk_model import build_walk
from qrmc.errors import InputError
from qrmc.files.manifest import CHANNELS
from qrmc.files.atomic import sha256_file
from qrmc.qasm import emit_qasm, for_profile
from qrmc.reference import exponential_lightmap
from support.sim import statevector
from support.walk_numpy import reference_state

BOX8 = textwrap.dedent("""\
    name: box8
    size: [8, 8, 8]
    steps: 2
    directions: cube26
    materials:
      air: {type: air}
      wall: {type: lambertian, reflectance: 0.5}
      light: {type: lambertian, reflectance: 0.5, emission: 1.0}
    fill: wall
    boxes:
      - {material: air, min: [2, 2, 2], max: [5, 5, 5]}
      - {material: light, min: [3, 1, 3], max: [4, 1, 4]}
    pixels: {cells: [[3, 3, 3], [4, 4, 4]]}
    """)

OPEN_BOXES = textwrap.dedent("""\
    name: open
    size: [4, 4]
    steps: 2
    directions: compass8
    materials:
      air: {type: air}
      wall: {type: lambertian, reflectance: 0.5}
      light: {type: lambertian, reflectance: 0.5, emission: 1.0}
    fill: air
    boxes:
      - {material: wall, min: [0, 0], max: [3, 0]}
      - {material: light, min: [1, 0], max: [1, 0]}
    pixels: {cells: [[1, 1]]}
    """)

CIRCLE_IN_4 = textwrap.dedent("""\
    name: circ
    size: [4, 4]
    steps: 2
    directions: circle:64
    materials:
      air: {type: air}
      wall: {type: lambertian, reflectance: 0.5}
      light: {type: lambertian, reflectance: 0.5, emission: 1.0}
    legend: {".": air, "#": wall, "L": light}
    layers:
      - |
        #L##
        #..#
        #..#
        ####
    """)

# a wall voxel whose normal override is tangent to the walker's direction lets it pass into the wall
TANGENT = textwrap.dedent("""\
    name: tangent
    size: [8, 8]
    steps: 2
    directions: compass8
    materials:
      air: {type: air}
      wall: {type: lambertian, reflectance: 0.5}
      light: {type: lambertian, reflectance: 0.5, emission: 1.0}
    fill: wall
    boxes:
      - {material: air, min: [2, 2], max: [5, 5]}
      - {material: light, min: [3, 1], max: [4, 1]}
    normals:
      - {at: [1, 2], normal: [0, 1]}
    pixels: {cells: [[2, 2]]}
    """)


def brute_force_walks(model):
    """Per pixel: every voxel where a branch meets a coin (x0..x_{s-1}), every voxel it reaches
    (x0..x_s), and whether a branch leaves the grid; plain recursion over direction choices."""
    table, f = model.table, model.table.fraction_bits
    d, size = table.count, model.scene.size
    out = []
    for px in model.pixels:
        coin_vox, seen, left = set(), set(), []

        def walk(pos, w, i):
            vox = tuple(p >> f for p in pos)
            seen.add(vox)
            if i == model.steps:
                return
            coin_vox.add(vox)
            c = model.coin_of[vox]
            nxt = [w] if c < 0 else [v for v in range(d) if abs(model.coins[c][v, w]) > 1e-12]
            for v in nxt:
                new = tuple(p + int(table.shifts[v, a]) for a, p in enumerate(pos))
                if any(not 0 <= q >> f < n or q < 0 for q, n in zip(new, size)):
                    left.append((vox, v))
                    continue
                walk(new, v, i + 1)

        for w in (range(d) if px.kind == "air" else [px.direction]):
            walk(model.start_position(px.cell), w, 0)
        out.append((coin_vox, seen, left))
    return out


def _model(path):
    return build_walk(load_scene(path))


@pytest.mark.parametrize("name", ["tiny2d", "mirror2d", "room2d"])
def test_walk_support_is_the_brute_force_reachable_set(name):
    m = _model(scene_path(name))
    support = check_walks(m)
    for k, (coin_vox, _, left) in enumerate(brute_force_walks(m)):
        assert not left
        assert support.coin_points[k] == {voxel_point(m, v) for v in coin_vox}, m.pixels[k].cell


def test_issue10_box_with_thick_walls_compiles(scene_file, tmp_path):
    # the old check looked at the states between R's X gates and refused it ("reaches voxel [0, 0, 0]")
    path = scene_file(BOX8)
    m = _model(path)
    support = check_walks(m)
    brute = brute_force_walks(m)
    interior = {c for c in np.ndindex(m.scene.size)
                if m.scene.material_at(c).is_surface and m.coin_of[c] < 0}
    for k, (coin_vox, seen, left) in enumerate(brute):
        assert not left and not seen & interior
        assert support.coin_points[k] == {voxel_point(m, v) for v in coin_vox}
    res = compile_scene(path, str(tmp_path / "out"))
    assert len(res.manifest["files"]) == 6
    assert res.stats["summary"]["total_cx"] > 0


def _cli_error(args):
    result = CliRunner().invoke(cli, args)
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    return result.output.strip().splitlines()[-1]


@pytest.mark.parametrize("text,field,line,words", [
    (OPEN_BOXES, "boxes[0]", 11, ["open boundary", "pixel [1, 1]", "leaves the grid"]),
    (CIRCLE_IN_4, "layers", 11, ["open boundary", "leaves the grid at step 1"]),
    (TANGENT, "fill", 9, ["reaches voxel [0, 2]", "no air neighbour", "'normals'"]),
])
def test_bad_walks_name_the_field_and_reference_says_the_same(scene_file, tmp_path, text, field, line, words):
    path = scene_file(text)
    left = brute_force_walks(_model(path))
    assert any(lf for _, _, lf in left) == (field != "fill")  # the brute force agrees a walker leaves
    with pytest.raises(InputError) as info:
        check_walks(_model(path))
    err = info.value
    assert (err.file, err.field, err.line) == (path, field, line)
    for w in words:
        assert w in str(err)
    compiled = _cli_error(["compile", path, "-o", str(tmp_path / "out"), "--quiet"])
    referenced = _cli_error(["reference", path, "-o", str(tmp_path / "ref.npy")])
    assert compiled == referenced == f"qrmc: error: {err}"
    assert not (tmp_path / "out").exists() and not (tmp_path / "ref.npy").exists()


def test_reference_functions_raise_input_error_on_open_scenes(scene_file):
    with pytest.raises(InputError, match="outside the grid"):
        exponential_lightmap(_model(scene_file(OPEN_BOXES)))


@pytest.mark.parametrize("name", ["tiny2d", "mirror2d"])
def test_reachable_only_coins_keep_the_contract_statevector(name):
    m = _model(scene_path(name))
    data, support = scene_circuit_data(m), check_walks(m)
    for k, pixel in enumerate(m.pixels[::3]):
        ch = k % 3
        k = m.pixels.index(pixel)
        for grouped in (False, True):
            o = assemble(m, pixel, ch, grouped=grouped, data=data, coin_points=support.coin_points[k])
            sv = statevector(lower(o))
            ref = reference_state(m, pixel, ch, o.layout)
            assert np.max(np.abs(sv - ref)) < 1e-12, (pixel.cell, ch, grouped)


def _files(folder):
    return {n: open(os.path.join(folder, n), "rb").read() for n in sorted(os.listdir(folder))}


@pytest.mark.parametrize("name", ["tiny2d", "mirror2d"])
def test_fast_parallel_compile_writes_the_plain_serial_files(name, tmp_path):
    path = scene_path(name)
    serial = compile_scene(path, str(tmp_path / "serial"), workers=1)
    pooled = compile_scene(path, str(tmp_path / "pooled"), workers=2)
    a, b = _files(serial.out_dir), _files(pooled.out_dir)
    sa, sb = json.loads(a.pop("stats.json")), json.loads(b.pop("stats.json"))
    sa.pop("compile_seconds"), sb.pop("compile_seconds")
    assert a == b and sa == sb
    # the plain path: one oracle at a time, whole-grid coin covers, no memo, no shared circuits
    m = _model(path)
    sha = sha256_file(path)
    names = [e["file"] for e in serial.manifest["files"]]
    expected_names = []
    for pixel in m.pixels:
        for ch in range(len(CHANNELS)):
            o = optimize(assemble(m, pixel, ch))
            text = emit_qasm(for_profile(lower(o), "portable"),
                             header=file_header(m, o, pixel, ch, "portable", "openqasm", sha),
                             measure=o.objective)
            fname = f"px_{pixel.label}_{CHANNELS[ch]}.qasm"
            expected_names.append(fname)
            assert a[fname] == text.encode(), fname
    assert names == expected_names


def test_workers_must_be_positive(tmp_path):
    with pytest.raises(InputError, match="worker"):
        compile_scene(scene_path("tiny2d"), str(tmp_path / "o"), workers=0)
    assert _cli_error(["compile", scene_path("tiny2d"), "-o", str(tmp_path / "o"), "--workers", "0"])
