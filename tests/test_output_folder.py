"""compile / grover / render never delete what qrmc did not write; interrupted compiles leave nothing forever."""

import hashlib
import json
import os
import signal
import subprocess
import sys
import time

import pytest
from click.testing import CliRunner

from conftest import ROOT, scene_path
from qrmc.cli import cli
from qrmc.files.atomic import staged_directory
from qrmc.files.output_folder import COMPILE_OUTPUT, STAGING_MARKER, clean_stale_stages

# one pixel, three oracles: the cheapest real compile
SMALL = open(scene_path("tiny2d")).read() + "pixels: {cells: [[1, 1]]}\n"


def compile_cli(*args):
    return CliRunner().invoke(cli, ["compile", *map(str, args), "--quiet"])


def tree(folder):
    """Every file under folder with its sha256: what must survive a refused compile."""
    out = {}
    for dirpath, _, files in os.walk(folder):
        for f in files:
            p = os.path.join(dirpath, f)
            out[os.path.relpath(p, folder)] = hashlib.sha256(open(p, "rb").read()).hexdigest()
    return out


@pytest.fixture
def proj(tmp_path):
    p = tmp_path / "proj"
    p.mkdir()
    (p / "scene.yaml").write_text(SMALL)
    (p / "notes.txt").write_text("mine\n")
    return p


@pytest.fixture(scope="module")
def compiled(tmp_path_factory):
    """A real compile output to copy from (module scope: one compile)."""
    base = tmp_path_factory.mktemp("compiled")
    (base / "scene.yaml").write_text(SMALL)
    res = compile_cli(base / "scene.yaml", "-o", base / "out")
    assert res.exit_code == 0, res.output
    return base / "out"


def test_output_folder_holding_the_scene_is_refused(proj):
    before = tree(proj)
    res = compile_cli(proj / "scene.yaml", "-o", proj)
    assert res.exit_code == 2, res.output
    assert str(proj) in res.output and "scene.yaml" in res.output
    assert tree(proj) == before  # used to delete scene.yaml and notes.txt
    assert sorted(os.listdir(proj.parent)) == ["proj"]


def test_dot_from_the_scene_folder_is_refused(proj, monkeypatch):
    monkeypatch.chdir(proj)
    before = tree(proj)
    res = compile_cli("scene.yaml", "-o", ".")
    assert res.exit_code == 2, res.output
    assert tree(proj) == before


def test_ancestor_of_the_scene_is_refused(proj):
    before = tree(proj.parent)
    res = compile_cli(proj / "scene.yaml", "-o", proj.parent)
    assert res.exit_code == 2 and tree(proj.parent) == before


def test_folder_with_foreign_files_is_refused(tmp_path, proj):
    out = tmp_path / "out"
    out.mkdir()
    (out / "data.csv").write_text("1,2\n")
    res = compile_cli(proj / "scene.yaml", "-o", out)
    assert res.exit_code == 2 and str(out) in res.output and "data.csv" in res.output, res.output
    assert (out / "data.csv").read_text() == "1,2\n"


def test_previous_output_with_a_foreign_file_is_refused(tmp_path, proj, compiled):
    import shutil
    out = tmp_path / "out"
    shutil.copytree(compiled, out)
    (out / "run").mkdir()
    (out / "run" / "results.jsonl").write_text("{}\n")
    (out / "run" / "my-plot.png").write_bytes(b"png")
    before = tree(out)
    res = compile_cli(proj / "scene.yaml", "-o", out)
    assert res.exit_code == 2 and "run/my-plot.png" in res.output, res.output
    assert tree(out) == before


@pytest.mark.parametrize("manifest", ['{"format": "something-else/1", "files": []}', "not json", "[]"])
def test_folder_with_a_foreign_manifest_is_refused(tmp_path, proj, manifest):
    out = tmp_path / "out"
    out.mkdir()
    (out / "manifest.json").write_text(manifest)
    res = compile_cli(proj / "scene.yaml", "-o", out)
    assert res.exit_code == 2 and "qrmc-manifest/1" in res.output, res.output
    assert (out / "manifest.json").read_text() == manifest


def test_previous_output_is_replaced(tmp_path, proj, compiled):
    import shutil
    out = tmp_path / "out"
    shutil.copytree(compiled, out)
    for sub, name in (("run", "results.jsonl"), ("run", "run.json"), ("estimate", "estimates.jsonl")):
        (out / sub).mkdir(exist_ok=True)
        (out / sub / name).write_text("{}\n")
    (out / "px_0_0_r.qasm").write_text("stale, but listed? no: not in the manifest\n")
    res = compile_cli(proj / "scene.yaml", "-o", out)
    assert res.exit_code == 2  # an unlisted .qasm is not qrmc's: refused
    os.unlink(out / "px_0_0_r.qasm")
    res = compile_cli(proj / "scene.yaml", "-o", out)
    assert res.exit_code == 0, res.output
    doc = json.load(open(out / "manifest.json"))
    assert sorted(os.listdir(out)) == sorted([e["file"] for e in doc["files"]] + ["manifest.json", "stats.json"])
    assert sorted(os.listdir(tmp_path)) == ["out", "proj"]  # no staging or old copies left


def test_empty_folder_is_used(tmp_path, proj):
    out = tmp_path / "out"
    out.mkdir()
    assert compile_cli(proj / "scene.yaml", "-o", out).exit_code == 0
    assert (out / "manifest.json").exists()


def test_symlink_and_file_outputs_are_refused(tmp_path, proj, compiled):
    link = tmp_path / "link"
    os.symlink(compiled, link)
    res = compile_cli(proj / "scene.yaml", "-o", link)
    assert res.exit_code == 2 and "symbolic link" in res.output
    (tmp_path / "file").write_text("x")
    for out in (tmp_path / "file", tmp_path / "file" / "out"):
        res = compile_cli(proj / "scene.yaml", "-o", out)
        assert res.exit_code == 2 and str(tmp_path / "file") in res.output and "Traceback" not in res.output
    assert (tmp_path / "file").read_text() == "x"


def test_long_output_names(tmp_path, proj):
    res = compile_cli(proj / "scene.yaml", "-o", tmp_path / ("o" * 250))  # staging name used to be too long
    assert res.exit_code == 0, res.output
    res = compile_cli(proj / "scene.yaml", "-o", tmp_path / ("o" * 300))
    assert res.exit_code == 2 and "too long" in res.output, res.output


def test_grover_refuses_a_foreign_folder_and_replaces_its_own(tmp_path, compiled):
    out = tmp_path / "g"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    res = CliRunner().invoke(cli, ["grover", str(compiled), "-k", "0", "-o", str(out), "--quiet"])
    assert res.exit_code == 2 and "keep.txt" in res.output, res.output
    os.unlink(out / "keep.txt")
    for k in ("0", "1"):  # the second run replaces the first one's output
        res = CliRunner().invoke(cli, ["grover", str(compiled), "-k", k, "-o", str(out), "--quiet"])
        assert res.exit_code == 0, res.output
    assert json.load(open(out / "grover.json"))["powers"] == [1]


def test_render_refuses_the_scene_folder(proj):
    before = tree(proj)
    res = CliRunner().invoke(cli, ["render", str(proj / "scene.yaml"), "-o", str(proj), "--quiet"])
    assert res.exit_code == 2 and str(proj) in res.output, res.output
    assert tree(proj) == before


def test_render_refuses_a_qasm_subfolder_it_did_not_write(tmp_path, proj):
    out = tmp_path / "r"
    (out / "qasm").mkdir(parents=True)
    (out / "qasm" / "mine.qasm").write_text("OPENQASM 3.0;\n")
    res = CliRunner().invoke(cli, ["render", str(proj / "scene.yaml"), "-o", str(out), "--quiet"])
    assert res.exit_code == 2 and "qasm/mine.qasm" in res.output, res.output


# --- interrupted compiles ----------------------------------------------------------------------------

def test_killed_compile_leaves_staging_that_the_next_compile_removes(tmp_path, proj):
    (proj / "full.yaml").write_text(open(scene_path("tiny2d")).read())  # 48 oracles: time to kill it
    out = tmp_path / "out"
    env = dict(os.environ, PYTHONPATH=ROOT)
    proc = subprocess.Popen([sys.executable, "-m", "qrmc.cli", "compile", str(proj / "full.yaml"), "-o", str(out),
                             "--quiet"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    stage = None
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and proc.poll() is None:
        stages = [n for n in os.listdir(tmp_path) if n.startswith(".out.staging-")]
        if stages and any(n.endswith(".qasm") for n in os.listdir(tmp_path / stages[0])):
            stage = tmp_path / stages[0]
            break
        time.sleep(0.05)
    assert stage is not None, "the compile finished before a file was written"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert stage.exists() and not out.exists()  # what a kill leaves: a partial staging folder
    foreign = tmp_path / ".out.staging-notqrmc"  # the same name pattern, but not made by qrmc: kept
    foreign.mkdir()
    (foreign / "x").write_text("x")
    res = compile_cli(proj / "scene.yaml", "-o", out)
    assert res.exit_code == 0, res.output
    assert not stage.exists()
    assert f"removed          {stage}" in res.output and "interrupted compile" in res.output
    assert foreign.exists() and (foreign / "x").read_text() == "x"
    assert sorted(os.listdir(tmp_path)) == [".out.staging-notqrmc", "out", "proj"]


def test_live_staging_is_not_removed(tmp_path):
    final = str(tmp_path / "out")
    with staged_directory(final, rule=COMPILE_OUTPUT) as stage:
        assert os.path.exists(os.path.join(stage, STAGING_MARKER))
        assert clean_stale_stages(final) == []  # another compile's check: this one is alive
        assert os.path.isdir(stage)
        open(os.path.join(stage, "manifest.json"), "w").write('{"format": "qrmc-manifest/1", "files": []}')
    assert sorted(os.listdir(final)) == ["manifest.json"]  # the marker does not reach the output


def test_old_copy_left_by_a_kill_is_removed(tmp_path, monkeypatch):
    """A kill between moving the old output aside and deleting it leaves `.out.old-*`: the next one cleans it."""
    final = str(tmp_path / "out")
    doc = '{"format": "qrmc-manifest/1", "files": []}'
    for _ in range(2):
        with staged_directory(final, rule=COMPILE_OUTPUT) as stage:
            open(os.path.join(stage, "manifest.json"), "w").write(doc)
    import qrmc.files.atomic as atomic
    monkeypatch.setattr(atomic.shutil, "rmtree", lambda *a, **k: None)  # the kill: old copy never deleted
    with staged_directory(final, rule=COMPILE_OUTPUT) as stage:
        open(os.path.join(stage, "manifest.json"), "w").write(doc)
    monkeypatch.undo()
    old = [n for n in os.listdir(tmp_path) if n.startswith(".out.old-")]
    assert len(old) == 1
    cleaned = []
    with staged_directory(final, rule=COMPILE_OUTPUT, cleaned=cleaned) as stage:
        open(os.path.join(stage, "manifest.json"), "w").write(doc)
    assert cleaned == [str(tmp_path / old[0])] and os.listdir(tmp_path) == ["out"]
