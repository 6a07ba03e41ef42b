"""Bad scenes: one InputError naming file, field and line; the CLI exits 2 and writes nothing."""

import os
import textwrap

import pytest
from click.testing import CliRunner

from qrmc.cli import cli
from qrmc.errors import InputError
from qrmc.compile.scene.loader import load_scene
from qrmc.compile.walk.walk_model import build_walk
from qrmc.compile.validate import check_walks

GOOD = textwrap.dedent("""\
    name: t
    size: [4, 4]
    steps: 2
    directions: compass8
    materials:
      air:   {type: air}
      wall:  {type: lambertian, reflectance: 0.5}
      light: {type: lambertian, reflectance: 0.5, emission: 1.0}
    legend: {".": air, "#": wall, "L": light}
    layers:
      - |
        #L##
        #..#
        #..#
        ####
    """)


def load(scene_file, text):
    scene = load_scene(scene_file(text))
    model = build_walk(scene)
    check_walks(model)
    return model


def expect(scene_file, text, field, line, words):
    with pytest.raises(InputError) as info:
        load(scene_file, text)
    err = info.value
    assert err.file and err.file.endswith("scene.yaml")
    assert err.field == field
    assert err.line == line
    for w in words:
        assert w in str(err), str(err)
    return err


def test_good_scene_loads(scene_file):
    model = load(scene_file, GOOD)
    assert model.scene.size == (4, 4)
    assert len(model.pixels) == 16


def test_unknown_top_key(scene_file):
    expect(scene_file, GOOD.replace("steps: 2", "steps: 2\nstpes: 3"), "stpes", 4, ["unknown key 'stpes'"])


def test_unknown_material_key(scene_file):
    text = GOOD.replace("{type: lambertian, reflectance: 0.5}", "{type: lambertian, reflectanc: 0.5}")
    expect(scene_file, text, "materials.wall.reflectanc", 7, ["unknown key"])


def test_wrong_type(scene_file):
    expect(scene_file, GOOD.replace("steps: 2", "steps: two"), "steps", 3, ["whole number"])


def test_reflectance_out_of_range(scene_file):
    text = GOOD.replace("{type: lambertian, reflectance: 0.5}", "{type: lambertian, reflectance: [0.5, 1.2, 0]}")
    expect(scene_file, text, "materials.wall.reflectance", 7, ["[0, 1]", "channel g"])


def test_negative_emission(scene_file):
    text = GOOD.replace("emission: 1.0", "emission: -1")
    expect(scene_file, text, "materials.light.emission", 8, [">= 0"])


def test_axis_not_power_of_two(scene_file):
    expect(scene_file, GOOD.replace("size: [4, 4]", "size: [4, 6]"), "size[1]", 2, ["power of two"])


def test_undefined_legend_character(scene_file):
    text = GOOD.replace("#..#\n    #..#", "#..#\n    #.?#")
    expect(scene_file, text, "layers[0]", 14, ["'?'", "x=2, y=2", "not in the legend"])


def test_row_of_wrong_length(scene_file):
    text = GOOD.replace("    ####\n", "    #####\n")
    expect(scene_file, text, "layers[0]", 15, ["row 3", "5 characters", "expected 4"])


def test_wrong_number_of_rows(scene_file):
    text = GOOD.replace("    ####\n", "")
    expect(scene_file, text, "layers[0]", 11, ["expected 4 rows"])


def test_open_boundary(scene_file):
    text = GOOD.replace("#..#\n    #..#", "#...\n    #..#")
    err = expect(scene_file, text, "layers", 11, ["open boundary", "leaves the grid"])
    assert "voxel [3, 1]" in str(err)


def test_unresolvable_direction_table(scene_file):
    text = GOOD.replace("directions: compass8", "directions: circle:16\nfraction_bits: 0")
    err = expect(scene_file, text, "fraction_bits", 5, ["cannot resolve", "fraction_bits: 1"])
    assert "both shift by" in str(err)


def test_unknown_direction_table(scene_file):
    expect(scene_file, GOOD.replace("compass8", "compas8"), "directions", 4, ["unknown direction table"])


def test_table_of_wrong_dimension(scene_file):
    expect(scene_file, GOOD.replace("compass8", "cube26"), "directions", 4, ["3D", "2D"])


def test_no_lambertian_coin_for_table(scene_file):
    # three directions pointing left, one right: a left-facing wall has 3 incoming, 1 outgoing
    text = GOOD.replace("directions: compass8",
                        "directions: {vectors: [[1, 0], [-1, 0], [-1, 1], [-1, -1], [0, 1], [0, -1]]}")
    expect(scene_file, text, "directions", 4, ["no unitary Lambertian coin"])


def test_mirror_not_in_table(scene_file):
    text = GOOD.replace("{type: lambertian, reflectance: 0.5}", "{type: specular, reflectance: 0.5}")
    text = text.replace("directions: compass8", "directions: {vectors: [[1, 0], [0, 1], [-1, 1], [0, -1], [-1, 0]]}")
    expect(scene_file, text, "directions", 4, ["mirror image", "not in the direction table"])


def test_unused_material(scene_file):
    text = GOOD.replace("  air:   {type: air}", "  air:   {type: air}\n  glass: {type: specular, reflectance: 1}")
    expect(scene_file, text, "materials.glass", 7, ["no voxel uses it"])


def test_unused_legend_character(scene_file):
    expect(scene_file, GOOD.replace('"L": light}', '"L": light, "x": wall}'), "legend.x", 9, ["not used"])


def test_unknown_material_in_legend(scene_file):
    expect(scene_file, GOOD.replace('"#": wall', '"#": wal'), "legend.#", 9, ["unknown material 'wal'"])


def test_duplicate_key(scene_file):
    expect(scene_file, GOOD.replace("steps: 2", "steps: 2\nsteps: 3"), None, 4, ["duplicate key 'steps'"])


def test_invalid_yaml(scene_file):
    with pytest.raises(InputError) as info:
        load(scene_file, "size: [4, 4\nsteps: 2\n")
    assert info.value.line is not None and "not valid YAML" in str(info.value)


def test_unreadable_file(tmp_path):
    with pytest.raises(InputError) as info:
        load_scene(str(tmp_path / "missing.yaml"))
    assert "missing.yaml" in str(info.value) and "cannot read" in str(info.value)


def test_camera_needs_a_3d_scene(scene_file):
    text = GOOD + "pixels: {camera: {eye: [1, 1, 1], look_at: [2, 2, 2], up: [0, 1, 0], fov: 60, resolution: [2, 2]}}\n"
    expect(scene_file, text, "pixels.camera", 16, ["needs a 3D scene"])


def test_interior_voxel_reached_needs_normal(scene_file):
    # a 1-voxel-thick block with air on two opposite sides: the derived normal cancels out
    text = textwrap.dedent("""\
        size: [4, 4]
        steps: 2
        directions: compass4
        materials:
          air: {type: air}
          wall: {type: lambertian, reflectance: 0.5}
          light: {type: lambertian, reflectance: 0.5, emission: 1}
        legend: {".": air, "#": wall, "L": light}
        layers:
          - |
            #L##
            .#.#
            ####
            ####
        """)
    with pytest.raises(InputError) as info:
        load(scene_file, text)
    assert "no air neighbour" in str(info.value) or "open boundary" in str(info.value)


@pytest.mark.parametrize("mutation", [
    ("steps: 2", "steps: 0"),
    ("size: [4, 4]", "size: [4]"),
    ("emission: 1.0", "emission: [1, 1]"),
])
def test_cli_exit_2_and_nothing_written(scene_file, tmp_path, mutation):
    path = scene_file(GOOD.replace(*mutation))
    out = tmp_path / "out"
    result = CliRunner().invoke(cli, ["compile", path, "-o", str(out), "--quiet"])
    assert result.exit_code == 2, result.output
    assert "scene.yaml" in result.output
    assert not out.exists()
    assert not [p for p in os.listdir(tmp_path) if p.startswith(".out")]
