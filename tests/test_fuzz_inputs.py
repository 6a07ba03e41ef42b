"""Property-based fuzzing of what `qrmc run` and `qrmc estimate` read: the manifest, the QASM folder and
the counts file.  The property: exit 0 or exit 2, never a traceback, nothing written on error, and the
message names the file.  A fast slice runs by default; `-m slow` runs >= 10,000 examples of each."""

import contextlib
import copy
import json
import os
import shutil
import tempfile

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import scene_path
from qrmc.cli import cli
from qrmc.compile.compiler import compile_scene
from qrmc.errors import InputError
from qrmc.run.counts import estimate_folder
from qrmc.run.oracle_files import load_oracle, read_oracles

FAST = settings(max_examples=30, deadline=None, suppress_health_check=list(HealthCheck), database=None)
SLOW = settings(max_examples=10_000, deadline=None, suppress_health_check=list(HealthCheck), database=None)

JSON = st.recursive(
    st.none() | st.booleans() | st.integers() | st.integers(-2, 20) | st.floats() | st.text(max_size=8)
    | st.sampled_from(["r", "g", "b", "px_1_1_r.qasm", "../x", "/etc/passwd", "openqasm", "compact"]),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=4),
    max_leaves=12)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    base = tmp_path_factory.mktemp("fz")
    (base / "one.yaml").write_text(open(scene_path("tiny2d")).read() + "pixels: {cells: [[1, 1]]}\n")
    out = base / "one"
    compile_scene(str(base / "one.yaml"), str(out), profile="compact")
    return str(out)


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


def _mutate(doc, data):
    doc = copy.deepcopy(doc)
    for _ in range(data.draw(st.integers(1, 3))):
        paths = list(_paths(doc))
        path = data.draw(st.sampled_from(paths))
        action = data.draw(st.sampled_from(["set", "delete", "duplicate"]))
        if not path:
            return data.draw(JSON) if action == "set" else doc
        parent = doc
        for p in path[:-1]:
            parent = parent[p]
        key = path[-1]
        if action == "set":
            parent[key] = data.draw(JSON)
        elif action == "delete":
            del parent[key]
        elif isinstance(parent, list):
            parent.append(copy.deepcopy(parent[key]))
    return doc


def _nothing_written(folder, before):
    return sorted(os.listdir(folder)) == before


def _check_refusal(folder, exc, named):
    assert isinstance(exc, InputError)
    assert exc.file and any(exc.file.endswith(n) for n in named), str(exc)
    out = os.path.join(folder, "run")
    res = CliRunner().invoke(cli, ["run", folder, "--quiet"])
    assert res.exit_code == 2, (res.output, res.exception)
    assert "Traceback" not in res.output and os.path.basename(exc.file) in res.output
    assert not os.path.exists(out)


def _listed_files(text):
    """The file names a manifest's files[] entries give (those that are strings)."""
    files = json.loads(text).get("files")
    return [e["file"] for e in files if isinstance(e, dict) and isinstance(e.get("file"), str)]


@contextlib.contextmanager
def _manifest_restored(folder):
    """(path, original bytes, listing) of the folder's manifest, put back afterwards."""
    path = os.path.join(folder, "manifest.json")
    original = open(path, "rb").read()
    try:
        yield path, original, sorted(os.listdir(folder))
    finally:
        open(path, "wb").write(original)


def _manifest_property(folder, data):
    with _manifest_restored(folder) as (path, original, before):
        doc = json.loads(original)
        if data.draw(st.booleans()):
            text = json.dumps(_mutate(doc, data)).encode()
        else:  # raw bytes: torn, binary, or a fragment of the real manifest
            cut = data.draw(st.integers(0, len(original)))
            text = data.draw(st.sampled_from([original[:cut], original[cut:] + original[:cut]])) \
                + data.draw(st.binary(max_size=8))
        open(path, "wb").write(text)
        try:
            read_oracles(folder)
        except InputError as exc:
            names = ["manifest.json"] + [f for f in os.listdir(folder) if f.endswith(".qasm")]
            if "but missing" in str(exc):  # a file the edited manifest lists and the folder lacks
                assert "manifest.json as files[" in str(exc), str(exc)
                names = [os.path.join(folder, f) for f in _listed_files(text)]
            _check_refusal(folder, exc, names)
        assert _nothing_written(folder, before)


@FAST
@given(data=st.data())
def test_fuzz_manifest_fast(folder, data):
    _manifest_property(folder, data)


@pytest.mark.parametrize("name", ["0", "px_9_9_r.qasm", "sub/px_1_1_r.qasm"])
def test_a_manifest_listing_a_missing_file_names_it_and_the_field(folder, name):
    # Found by the fuzz test above: the message named the missing file but not where it was listed.
    with _manifest_restored(folder) as (path, original, before):
        doc = json.loads(original)
        doc["files"][0]["file"] = name
        open(path, "w").write(json.dumps(doc))
        with pytest.raises(InputError) as info:
            read_oracles(folder)
        assert info.value.file == os.path.join(folder, name)
        assert f"{path} as files[0].file but missing" in str(info.value)
        _check_refusal(folder, info.value, [name])
        assert _nothing_written(folder, before)


@pytest.mark.slow
@SLOW
@given(data=st.data())
def test_fuzz_manifest_slow(folder, data):
    _manifest_property(folder, data)


QASM_TOKENS = ["qubit[3] q;", "cx q[0], q[1];", "U(0.1, 0, 0) q[0];", "ctrl @ x q[0], q[1];", "bit[1] c;",
               "c[0] = measure q[0];", "OPENQASM 3.0;", "include \"stdgates.inc\";", "gate g a { x a; }",
               "{", "}", ";", "q[99]", "\x00", "π", "//", "/*", "\n", "reset q;", "barrier q;"]


def _qasm_property(folder, data, tmp_root):
    work = os.path.join(tmp_root, "w")
    shutil.rmtree(work, ignore_errors=True)
    shutil.copytree(folder, work)
    _, entries = read_oracles(work)
    entry = data.draw(st.sampled_from(entries))
    text = open(entry.path, encoding="utf-8").read()
    lines = text.split("\n")
    for _ in range(data.draw(st.integers(1, 4))):
        i = data.draw(st.integers(0, len(lines)))
        op = data.draw(st.sampled_from(["insert", "delete", "replace", "truncate"]))
        token = data.draw(st.sampled_from(QASM_TOKENS) | st.text(max_size=12))
        if op == "insert":
            lines.insert(i, token)
        elif op == "delete" and i < len(lines):
            del lines[i]
        elif op == "replace" and i < len(lines):
            j = data.draw(st.integers(0, len(lines[i])))
            lines[i] = lines[i][:j] + token + lines[i][j + len(token):]
        elif op == "truncate":
            lines = lines[:i]
    blob = "\n".join(lines).encode("utf-8", "surrogatepass")
    if data.draw(st.integers(0, 9)) == 0:
        blob = data.draw(st.binary(max_size=64))
    open(entry.path, "wb").write(blob)
    before = sorted(os.listdir(work))
    try:
        _, entries = read_oracles(work, accept_edited=True)
        for e in entries:
            if e.file == entry.file:
                load_oracle(e)  # the preflight parse
    except InputError as exc:
        assert exc.file == entry.path, str(exc)
        res = CliRunner().invoke(cli, ["run", work, "--quiet", "--accept-edited"])
        assert res.exit_code == 2 and entry.file in res.output and "Traceback" not in res.output, res.output
    assert sorted(os.listdir(work)) == before


@FAST
@given(data=st.data())
def test_fuzz_qasm_folder_fast(folder, data, tmp_path_factory):
    _qasm_property(folder, data, str(tmp_path_factory.getbasetemp()))


@pytest.mark.slow
@SLOW
@given(data=st.data())
def test_fuzz_qasm_folder_slow(folder, data, tmp_path_factory):
    _qasm_property(folder, data, str(tmp_path_factory.getbasetemp()))


def _counts_entry(files):
    count = st.one_of(st.integers(0, 1000), st.integers(), JSON)
    return st.fixed_dictionaries(
        {"file": st.one_of(st.sampled_from(files), JSON), "k": st.one_of(st.integers(-1, 8), st.integers(), JSON),
         "counts": st.one_of(st.fixed_dictionaries({"0": count, "1": count}),
                             st.dictionaries(st.sampled_from(["0", "1", "00", "x"]), count, max_size=3), JSON)},
        optional={"extra": JSON})


def _counts_property(folder, data, tmp_root):
    files = [json.load(open(os.path.join(folder, "manifest.json")))["files"][i]["file"] for i in range(3)]
    doc = data.draw(st.one_of(
        st.fixed_dictionaries({"format": st.just("qrmc-counts/1"),
                               "counts": st.lists(_counts_entry(files), max_size=4)}),
        JSON))
    path = os.path.join(tmp_root, "counts.json")
    if data.draw(st.integers(0, 9)) == 0:
        open(path, "wb").write(data.draw(st.binary(max_size=40)))
    else:
        open(path, "w").write(json.dumps(doc))
    out = os.path.join(tmp_root, "est")
    shutil.rmtree(out, ignore_errors=True)
    try:
        estimate_folder(folder, path, out)
    except InputError as exc:
        assert exc.file == path, str(exc)
        assert not os.path.exists(out)
        res = CliRunner().invoke(cli, ["estimate", folder, "--counts", path, "-o", out])
        assert res.exit_code == 2 and "counts.json" in res.output and "Traceback" not in res.output
        assert not os.path.exists(out)
    else:
        assert os.path.exists(os.path.join(out, "estimates.jsonl"))


@FAST
@given(data=st.data())
def test_fuzz_counts_fast(folder, data, tmp_path_factory):
    _counts_property(folder, data, str(tmp_path_factory.getbasetemp()))


@pytest.mark.slow
@SLOW
@given(data=st.data())
def test_fuzz_counts_slow(folder, data, tmp_path_factory):
    _counts_property(folder, data, str(tmp_path_factory.getbasetemp()))
