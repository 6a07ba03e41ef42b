"""Property-based fuzzing of the scene loader through `qrmc compile`.

The property: exit 0 or exit 2, never a traceback; on exit 2 the message names the scene file and nothing
is written; on exit 0 the output folder holds a manifest.  Inputs are the shipped scenes mutated (keys and
values deleted, duplicated or replaced by random scalars, lists, huge numbers, empty values, unicode,
deep nesting), text-level edits of them, and random YAML.  A fast slice runs in the default suite;
`python -m pytest -m slow tests/test_scene_fuzz.py` runs >= 10,000 examples.
"""

from __future__ import annotations

import copy
import os
import tempfile

import pytest
import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings, strategies as st

from conftest import scene_path
from qrmc.cli import cli
from qrmc.compile.scene.loader import load_scene
from qrmc.compile.validate import check_walks
from qrmc.compile.walk.walk_model import build_walk
from qrmc.errors import InputError

SMALL = """\
name: small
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
pixels: {cells: [[1, 1]]}
"""
FAST_BASES = [SMALL, open(scene_path("tiny2d")).read(), open(scene_path("mirror2d")).read()]
SLOW_BASES = FAST_BASES + [open(scene_path("room2d")).read()]
MAX_COMPILED_ORACLES = 3  # a valid mutant with more pixels is loaded and validated, not compiled

WORDS = ["", "air", "lambertian", "specular", "lightmap", "compass4", "compass8", "cube6", "cube26", "circle:8",
         "circle:0", "circle:99999999999999999999", "auto", "---", "~", "null", "true", "1e6", "1.0e6", ".5",
         "-0", "0x10", "0o7", "1_000", ".inf", ".nan", "#", ".", "L", "\u00e9", "\u2603", "\U0001f600", "\t",
         "a: b", "[1, 2", "{", "*x", "&x", "!!binary", "/dev/zero", "/etc/passwd", "../x.yaml", "x" * 300]
KEYS = ["name", "size", "steps", "directions", "fraction_bits", "materials", "legend", "fill", "layers",
        "boxes", "normals", "pixels", "cells", "camera", "file", "vectors", "step", "type", "reflectance",
        "emission", "material", "min", "max", "at", "normal", ".", "#", "L"]

scalars = st.one_of(
    st.none(), st.booleans(),
    st.integers(-5, 40),
    st.integers(),
    st.sampled_from([2 ** 31, 2 ** 63, 2 ** 64 + 1, 10 ** 30, -(2 ** 63), 65536, 1 << 18]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(WORDS),
    st.text(max_size=12),
)
values = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=4),
    st.dictionaries(st.one_of(st.sampled_from(KEYS), st.text(max_size=6)), inner, max_size=4)),
    max_leaves=12)


def _paths(tree, prefix=()):
    """Every (container path, key) in a parsed YAML tree."""
    out = []
    if isinstance(tree, dict):
        items = list(tree.items())
    elif isinstance(tree, list):
        items = list(enumerate(tree))
    else:
        return out
    for k, v in items:
        out.append((prefix, k))
        out.extend(_paths(v, prefix + (k,)))
    return out


def _get(tree, path):
    for k in path:
        tree = tree[k]
    return tree


@st.composite
def mutated_scene(draw, bases):
    """A shipped scene with 1-4 random tree edits, dumped back to YAML."""
    tree = copy.deepcopy(yaml.safe_load(draw(st.sampled_from(bases))))
    for _ in range(draw(st.integers(1, 4))):
        paths = _paths(tree)
        if not paths:
            break
        parent_path, key = draw(st.sampled_from(paths))
        parent = _get(tree, parent_path)
        op = draw(st.sampled_from(["delete", "replace", "replace", "empty", "duplicate", "add_key", "wrap",
                                   "nest", "one_cell"]))
        if op == "delete":
            del parent[key]
        elif op == "replace":
            parent[key] = draw(values)
        elif op == "empty":
            parent[key] = None
        elif op == "duplicate" and isinstance(parent, list):
            parent.insert(key, copy.deepcopy(parent[key]))
        elif op == "add_key" and isinstance(parent, dict):
            parent[draw(st.sampled_from(KEYS))] = draw(values)
        elif op == "wrap":
            parent[key] = [parent[key]]
        elif op == "nest":
            deep = parent[key]
            for _ in range(draw(st.integers(1, 200))):
                deep = [deep]
            parent[key] = deep
        elif op == "one_cell" and isinstance(tree, dict):
            tree["pixels"] = {"cells": [[draw(st.integers(-1, 4)), draw(st.integers(-1, 4))]]}
    try:
        return yaml.safe_dump(tree, allow_unicode=True, sort_keys=False)
    except RecursionError:
        return yaml.safe_dump({"deep": "too deep to dump"})


@st.composite
def edited_text(draw, bases):
    """A shipped scene with line-level edits: empty values, cut lines, document markers, raw junk."""
    lines = draw(st.sampled_from(bases)).splitlines()
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.integers(0, len(lines) - 1))
        op = draw(st.sampled_from(["empty_value", "cut", "delete", "insert", "junk", "dup"]))
        if op == "empty_value" and ":" in lines[i]:
            lines[i] = lines[i].split(":", 1)[0] + ":"
        elif op == "cut":
            lines[i] = lines[i][:draw(st.integers(0, len(lines[i])))]
        elif op == "delete":
            del lines[i]
        elif op == "insert":
            lines.insert(i, draw(st.sampled_from(["---", "...", "%YAML 1.1", "? x", "- a", "a: &x [*x]",
                                                  "steps: 2", "<<: *a", "[" * 2000 + "]" * 2000])))
        elif op == "junk":
            lines[i] = draw(st.text(max_size=20))
        elif op == "dup":
            lines.insert(i, lines[i])
        if not lines:
            lines = [""]
    return "\n".join(lines) + draw(st.sampled_from(["\n", "", "\n---\n", "\n...\n"]))


def random_yaml():
    return st.one_of(values.map(lambda v: yaml.safe_dump(v, allow_unicode=True)), st.text(max_size=200))


def scene_texts(bases):
    return st.one_of(mutated_scene(bases), mutated_scene(bases), edited_text(bases), random_yaml())


def check_property(text: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "scene.yaml")
        with open(path, "w", encoding="utf-8", errors="surrogatepass") as fh:
            fh.write(text)
        out = os.path.join(tmp, "out")
        model = None
        try:
            model = build_walk(load_scene(path))
            check_walks(model)
        except InputError as exc:
            assert exc.file == path, str(exc)
            assert len(str(exc)) < 1200, str(exc)
            model = None
        if model is not None and len(model.pixels) * 3 > MAX_COMPILED_ORACLES:
            return  # valid, and too big to compile per example
        res = CliRunner().invoke(cli, ["compile", path, "-o", out, "--quiet"])
        assert res.exception is None or isinstance(res.exception, SystemExit), (res.output, res.exc_info)
        assert "Traceback" not in res.output
        if model is None:
            assert res.exit_code == 2, res.output
            assert path in res.output
            assert sorted(os.listdir(tmp)) == ["scene.yaml"], os.listdir(tmp)  # nothing written
        else:
            assert res.exit_code == 0, res.output
            assert os.path.isfile(os.path.join(out, "manifest.json"))


_FUZZ = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@settings(max_examples=100, **_FUZZ)
@given(scene_texts(FAST_BASES))
def test_loader_fuzz_fast(text):
    check_property(text)


@pytest.mark.slow
@settings(max_examples=10_000, **_FUZZ)
@given(scene_texts(SLOW_BASES))
def test_loader_fuzz_10000(text):
    check_property(text)


@pytest.mark.parametrize("text", [
    "steps:\n", "---\n", "a: &x [*x]\n", "[" * 5000 + "]" * 5000 + "\n", "- " * 3000 + "x\n",
    "size: !!float abc\n", "size: !!int 12x\n", "size: !!binary '%%'\n", "size: !custom 3\n",
    "size: [4, 4]\nsteps: " + "9" * 6000 + "\n", "? [a, b]\n: 1\n", "<<: {a: 1}\n",
])
def test_known_crashers(text):
    """Inputs that once crashed the loader (or could): each is one clean exit 2."""
    check_property(text)
