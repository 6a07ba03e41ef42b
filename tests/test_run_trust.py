"""`qrmc run` trusts nothing it reads: hashes, the manifest, old results, links, options, other runs."""

import json
import math
import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given
from hypothesis import settings as hypothesis_settings
from hypothesis import strategies as st

from conftest import ROOT, scene_path
from qrmc.cli import cli
from qrmc.compile.compiler import compile_scene
from qrmc.errors import InputError, RunFailure
from qrmc.run import RunSettings, run_folder

FAST = RunSettings(estimator="mc", epsilon=None, max_oracle_calls=200, seed=1)


def _compile(base, name, extra):
    text = open(scene_path("tiny2d")).read() + extra
    (base / f"{name}.yaml").write_text(text)
    out = base / name
    compile_scene(str(base / f"{name}.yaml"), str(out), profile="compact")
    return str(out)


@pytest.fixture(scope="module")
def few(tmp_path_factory):
    """tiny2d, two pixels: 6 files, several distinct oracles."""
    return _compile(tmp_path_factory.mktemp("few"), "few", "pixels: {cells: [[1, 1], [2, 2]]}\n")


@pytest.fixture
def src(few, tmp_path):
    dst = tmp_path / "src"
    shutil.copytree(few, dst)
    return str(dst)


def manifest(folder):
    return json.load(open(os.path.join(folder, "manifest.json")))


def live_files(folder):
    return [e["file"] for e in manifest(folder)["files"] if not e["trivially_zero"]]


def exact_probability(path, objective):
    """Pr(objective = 1) of a QASM file by Qiskit's own statevector: independent of the runner."""
    from qiskit.quantum_info import Statevector
    from qiskit_qasm3_import import parse
    qc = parse(open(path).read())
    qc.remove_final_measurements()
    probs = Statevector(qc).probabilities([objective])
    return float(probs[1])


def bump_an_angle(path):
    """Change one digit of one angle, keeping the file's width."""
    text = open(path).read()
    m = re.search(r"U\((\d)\.(\d)", text) or re.search(r"\((\d)\.(\d)", text)
    assert m, "no angle to edit"
    i = m.start(2)
    new = text[:i] + str((int(text[i]) + 3) % 10) + text[i + 1:]
    assert len(new) == len(text) and new != text
    open(path, "w").write(new)


# 1. hashes ------------------------------------------------------------------------------------------

def test_an_edited_file_is_refused_before_any_work(src, tmp_path):
    victim = live_files(src)[0]
    bump_an_angle(os.path.join(src, victim))
    out = tmp_path / "r"
    with pytest.raises(InputError, match="changed since it was compiled") as info:
        run_folder(src, FAST, str(out))
    assert victim in str(info.value) and not out.exists()
    res = CliRunner().invoke(cli, ["run", src, "-o", str(out), "--quiet"])
    assert res.exit_code == 2 and victim in res.output and "--accept-edited" in res.output


def test_a_file_changed_after_the_run_hashed_it_is_refused(src):
    # workers read each oracle again, possibly minutes after read_oracles hashed it
    from qrmc.run.oracle_files import load_oracle, read_oracles
    _, entries = read_oracles(src)
    entry = next(e for e in entries if e.file == live_files(src)[0])
    assert load_oracle(entry).num_qubits == entry.num_qubits  # unchanged: it loads
    bump_an_angle(entry.path)
    with pytest.raises(InputError, match="changed while this run was reading it") as info:
        load_oracle(entry)
    assert entry.file in str(info.value)


def test_swapped_files_of_the_same_width_are_refused(src, tmp_path):
    man = manifest(src)
    sizes = {}
    for e in man["files"]:
        sizes.setdefault(os.path.getsize(os.path.join(src, e["file"])), []).append(e["file"])
    pair = next((v for v in sizes.values() if len(v) > 1 and
                 open(os.path.join(src, v[0])).read() != open(os.path.join(src, v[1])).read()), None)
    if pair is None:  # no two files of one width: swap any two different ones, the check is the same
        pair = live_files(src)[:2]
    a, b = (os.path.join(src, p) for p in pair[:2])
    ta, tb = open(a).read(), open(b).read()
    open(a, "w").write(tb)
    open(b, "w").write(ta)
    with pytest.raises(InputError, match="changed since it was compiled"):
        run_folder(src, FAST, str(tmp_path / "r"))


def test_accept_edited_runs_the_file_as_it_is_and_records_it(src, tmp_path):
    man = manifest(src)
    entry = next(e for e in man["files"] if not e["trivially_zero"])
    path = os.path.join(src, entry["file"])
    bump_an_angle(path)
    out = tmp_path / "r"
    res = CliRunner().invoke(cli, ["run", src, "-o", str(out), "--quiet", "--accept-edited",
                                   "--estimator", "mc", "--max-oracle-calls", "100"])
    assert res.exit_code == 0, res.output
    assert "accepted 1 edited file" in res.output and entry["file"] in res.output
    doc = json.load(open(out / "run.json"))
    import hashlib
    now = hashlib.sha256(open(path, "rb").read()).hexdigest()
    assert doc["accepted_edits"] == [{"file": entry["file"], "manifest_sha256": entry["sha256"], "sha256": now}]
    rec = next(json.loads(line) for line in open(out / "results.jsonl") if entry["file"] in line)
    assert rec["sha256"] == now
    assert rec["exact_a"] == pytest.approx(exact_probability(path, entry["objective"]), abs=1e-9)


# 2. the manifest ------------------------------------------------------------------------------------

def _set(path_parts, value):
    def change(doc):
        node = doc
        for p in path_parts[:-1]:
            node = node[p]
        if value is KeyError:
            del node[path_parts[-1]]
        else:
            node[path_parts[-1]] = value
    return change


def _dup_entry(doc):
    doc["files"].append(dict(doc["files"][0]))


def _dup_cell(doc):
    doc["files"].append(dict(doc["files"][0], file=doc["files"][1]["file"]))
    doc["files"][1] = dict(doc["files"][1], file="unused_name.qasm")


MANIFEST_CASES = [
    (_set(["files", 0, "pixel"], [-1, 0]), "files[0].pixel[0]"),
    (_set(["files", 0, "pixel"], [1]), "files[0].pixel"),
    (_set(["files", 0, "pixel"], [1, 1, 0]), "files[0].pixel"),
    (_set(["files", 0, "pixel"], [99, 99]), "files[0].pixel"),
    (_set(["files", 0, "pixel"], [1.0, 1]), "files[0].pixel[0]"),
    (_set(["files", 0, "channel"], "x"), "files[0].channel"),
    (_set(["scene"], KeyError), "scene"),
    (_set(["scene", "size"], [4]), "scene.size"),
    (_set(["files", 0, "sha256"], KeyError), "files[0].sha256"),
    (_set(["files", 0, "value_scale"], 0), "files[0].value_scale"),
    (_set(["files", 0, "value_scale"], -2.0), "files[0].value_scale"),
    (_set(["files", 0, "value_scale"], "2"), "files[0].value_scale"),
    (_set(["files", 0, "objective"], 99), "files[0].objective"),
    (_set(["files", 0, "num_qubits"], True), "files[0].num_qubits"),
    (_set(["target"], "quil"), "target"),
    (_set(["profile"], "tiny"), "profile"),
    (_set(["format"], "qrmc-manifest/0"), "format"),
    (_set(["files", 0, "file"], "/etc/passwd"), "files[0].file"),
    (_set(["files", 0, "file"], "../outside.qasm"), "files[0].file"),
    (_set(["files", 0, "file"], "a/./b.qasm"), "files[0].file"),
    (_set(["files"], {"a": 1}), "files"),
    (_dup_entry, "files[N].file"),
    (_dup_cell, "files[N].pixel"),
]


@pytest.mark.parametrize("change,field", MANIFEST_CASES)
def test_the_whole_manifest_is_checked_before_any_work(src, tmp_path, change, field):
    path = os.path.join(src, "manifest.json")
    doc = json.load(open(path))
    field = field.replace("[N]", f"[{len(doc['files'])}]")
    change(doc)
    json.dump(doc, open(path, "w"))
    out = tmp_path / "r"
    with pytest.raises(InputError) as info:
        run_folder(src, FAST, str(out))
    assert info.value.field == field, str(info.value)
    assert info.value.file == path and not out.exists()
    res = CliRunner().invoke(cli, ["run", src, "-o", str(out), "--quiet"])
    assert res.exit_code == 2 and "manifest.json" in res.output and field in res.output
    assert "Traceback" not in res.output


def test_an_infinite_or_nan_value_scale_is_refused(src, tmp_path):
    path = os.path.join(src, "manifest.json")
    text = open(path).read()
    first = manifest(src)["files"][0]["value_scale"]
    for literal in ("1e999", "NaN"):
        open(path, "w").write(text.replace(f'"value_scale": {first!r}', f'"value_scale": {literal}', 1))
        with pytest.raises(InputError) as info:
            run_folder(src, FAST, str(tmp_path / "r"))
        assert "manifest.json" in str(info.value)


def test_a_qasm_link_leaving_the_folder_is_not_read(src, tmp_path):
    victim = live_files(src)[0]
    outside = tmp_path / "elsewhere.qasm"
    shutil.copy(os.path.join(src, victim), outside)  # same content: only the link is wrong
    os.remove(os.path.join(src, victim))
    os.symlink(outside, os.path.join(src, victim))
    with pytest.raises(InputError, match="leads outside") as info:
        run_folder(src, FAST, str(tmp_path / "r"))
    assert info.value.field.endswith(".file") and "manifest.json" in str(info.value)


# 3. resume ------------------------------------------------------------------------------------------

def test_a_made_up_result_is_recomputed_not_used(src, tmp_path):
    out = tmp_path / "r"
    full = {r["file"]: r for r in run_folder(src, FAST, str(out)).records}
    lines = (out / "results.jsonl").read_text().splitlines()
    rec = json.loads(lines[2])
    rec["value"] = 123
    lines[2] = json.dumps(rec)
    other = json.loads(lines[4])
    other["sha256"] = "0" * 64
    lines[4] = json.dumps(other)
    (out / "results.jsonl").write_text("\n".join(lines) + "\n")
    res = run_folder(src, FAST, str(out))
    assert set(res.recomputed) == {rec["file"], other["file"]}
    assert res.skipped == len(full) - 2
    got = {r["file"]: r for r in res.records}
    for name in (rec["file"], other["file"]):
        assert got[name]["value"] == full[name]["value"] == pytest.approx(2.0 * got[name]["estimate"])
    assert all(json.loads(line)["value"] != 123 for line in open(out / "results.jsonl"))


@pytest.mark.parametrize("tamper", [
    lambda r: r.update(estimate=r["ci"][1] + 0.1, value=2 * (r["ci"][1] + 0.1)),  # outside its interval
    lambda r: r.update(estimate=1.5, ci=[0, 1.5], value=3.0),
    lambda r: r.update(oracle_calls=r["oracle_calls"] + 1),
    lambda r: r.update(records=[[0, 5, 9]]),
    lambda r: r.update(pixel=[0, 0]),
    lambda r: r.update(channel="g" if r["channel"] != "g" else "b"),
    lambda r: r.update(estimator="iqae"),
    lambda r: r.update(file="not_a_file.qasm"),
])
def test_records_that_do_not_verify_are_not_reused(src, tmp_path, tamper):
    out = tmp_path / "r"
    run_folder(src, FAST, str(out))
    lines = (out / "results.jsonl").read_text().splitlines()
    rec = json.loads(lines[0])
    name = rec["file"]
    tamper(rec)
    lines[0] = json.dumps(rec)
    (out / "results.jsonl").write_text("\n".join(lines) + "\n")
    res = run_folder(src, FAST, str(out))
    assert res.skipped == len(lines) - 1
    if rec["file"] == name:
        assert name in res.recomputed
    else:  # a line for a file the manifest does not list is dropped; the real file is run again
        assert rec["file"] not in (out / "results.jsonl").read_text() and name in {r["file"] for r in res.records}


def test_results_outside_a_recompiled_folder_do_not_resume(tmp_path):
    src = _compile(tmp_path, "scene", "pixels: {cells: [[1, 1]]}\n")
    out = tmp_path / "results"
    assert CliRunner().invoke(cli, ["run", src, "-o", str(out), "--quiet", "--estimator", "mc",
                                    "--max-oracle-calls", "100"]).exit_code == 0
    shutil.rmtree(src)  # recompiled in place from a different scene (other emission)
    text = open(scene_path("tiny2d")).read().replace("emission: 1.0", "emission: 0.25")
    assert "0.25" in text
    text += "pixels: {cells: [[1, 1]]}\n"
    (tmp_path / "scene.yaml").write_text(text)
    compile_scene(str(tmp_path / "scene.yaml"), src, profile="compact")
    res = CliRunner().invoke(cli, ["run", src, "-o", str(out), "--quiet", "--estimator", "mc",
                                   "--max-oracle-calls", "100"])
    assert res.exit_code == 2 and "another (or an edited) scene" in res.output and "run.json" in res.output


def test_a_corrupt_run_json_is_a_clear_error(src, tmp_path):
    out = tmp_path / "r"
    run_folder(src, FAST, str(out))
    (out / "run.json").write_text("{ torn")
    res = CliRunner().invoke(cli, ["run", src, "-o", str(out), "--quiet", "--estimator", "mc",
                                   "--max-oracle-calls", "200", "--seed", "1"])
    assert res.exit_code == 2 and "run.json" in res.output and "Traceback" not in res.output
    (out / "run.json").write_text("[1, 2]")
    with pytest.raises(InputError, match="run settings"):
        run_folder(src, FAST, str(out))


@pytest.mark.parametrize("bad,line", [("[1, 2]", 2), ("123", 2), ("not json at all", 2)])
def test_a_bad_results_line_names_the_file_and_line(src, tmp_path, bad, line):
    out = tmp_path / "r"
    run_folder(src, FAST, str(out))
    lines = (out / "results.jsonl").read_text().splitlines()
    lines.insert(1, bad)
    (out / "results.jsonl").write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError) as info:
        run_folder(src, FAST, str(out))
    assert info.value.line == line and info.value.file.endswith("results.jsonl")
    res = CliRunner().invoke(cli, ["run", src, "-o", str(out), "--quiet", "--estimator", "mc",
                                   "--max-oracle-calls", "200", "--seed", "1"])
    assert res.exit_code == 2 and f"results.jsonl:{line}:" in res.output


# 4. one run per results folder ----------------------------------------------------------------------

HOLD = ("import sys, time; from qrmc.run.lock import folder_lock\n"
        "with folder_lock(sys.argv[1]):\n    print('held', flush=True); time.sleep(60)\n")


def test_a_second_run_on_a_locked_folder_says_who_holds_it(src, tmp_path):
    out = tmp_path / "r"
    out.mkdir()
    holder = subprocess.Popen([sys.executable, "-c", HOLD, str(out)], cwd=ROOT, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        res = subprocess.run([sys.executable, "-m", "qrmc.cli", "run", src, "-o", str(out), "--quiet",
                              "--estimator", "mc", "--max-oracle-calls", "100"],
                             cwd=ROOT, capture_output=True, text=True, timeout=300)
        assert res.returncode == 2, res.stderr
        assert f"pid {holder.pid}" in res.stderr and "started" in res.stderr and "Traceback" not in res.stderr
        assert not (out / "results.jsonl").exists() and not (out / "run.json").exists()
    finally:
        holder.kill()
        holder.wait()
    res = run_folder(src, FAST, str(out))  # the lock went with its process
    assert len(res.records) == len(manifest(src)["files"])


def test_two_real_runs_at_once_leave_one_set_of_results(src, tmp_path):
    out = tmp_path / "r"
    cmd = [sys.executable, "-m", "qrmc.cli", "run", src, "-o", str(out), "--quiet", "--estimator", "mc",
           "--max-oracle-calls", "200"]
    procs = [subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(2)]
    outs = [p.communicate(timeout=600) for p in procs]
    codes = sorted(p.returncode for p in procs)
    assert codes in ([0, 0], [0, 2]), outs
    if codes == [0, 2]:
        assert any("another qrmc run" in err for _, err in outs)
    names = [json.loads(line)["file"] for line in open(out / "results.jsonl")]
    assert sorted(names) == sorted(e["file"] for e in manifest(src)["files"])  # no duplicates


# 5. links out of the folder are never written through ----------------------------------------------

def test_a_run_folder_linked_outside_is_refused(src, tmp_path):
    outside = tmp_path / "outside"
    outside.mkdir()
    os.symlink(outside, os.path.join(src, "run"))
    res = CliRunner().invoke(cli, ["run", src, "--quiet", "--estimator", "mc", "--max-oracle-calls", "100"])
    assert res.exit_code == 2 and "outside the compile folder" in res.output
    assert os.listdir(outside) == []


def test_a_results_file_linked_outside_is_not_written_through(src, tmp_path):
    precious = tmp_path / "precious.txt"
    precious.write_text("keep me\n")
    out = tmp_path / "r"
    out.mkdir()
    os.symlink(precious, out / "results.jsonl")
    with pytest.raises(InputError, match="symbolic link"):
        run_folder(src, FAST, str(out))
    assert precious.read_text() == "keep me\n"


# 6. options -----------------------------------------------------------------------------------------

@pytest.mark.parametrize("args,option", [
    (["--epsilon", "0"], "--epsilon"), (["--epsilon", "-1"], "--epsilon"), (["--epsilon", "2"], "--epsilon"),
    (["--epsilon", "nan"], "--epsilon"), (["--max-oracle-calls", "0"], "--max-oracle-calls"),
    (["--max-oracle-calls", "-5"], "--max-oracle-calls"), (["--confidence", "0"], "--confidence"),
    (["--confidence", "1.5"], "--confidence"), (["--confidence", "nan"], "--confidence"),
    (["--estimator", "mc", "--epsilon", "1e-9"], "--epsilon"), (["--workers", "0"], "--workers"),
    (["--workers", "-3"], "--workers"),
])
def test_run_options_are_refused_before_any_work(src, tmp_path, args, option):
    out = tmp_path / "r"
    res = CliRunner().invoke(cli, ["run", src, "-o", str(out), "--quiet", *args])
    assert res.exit_code == 2 and option in res.output, res.output
    assert "Traceback" not in res.output and not out.exists()


@pytest.mark.parametrize("settings,option", [
    (RunSettings(epsilon=0.0), "--epsilon"), (RunSettings(epsilon=math.nan), "--epsilon"),
    (RunSettings(epsilon=None, max_oracle_calls=0), "--max-oracle-calls"),
    (RunSettings(confidence=math.inf), "--confidence"), (RunSettings(estimator="mc", epsilon=1e-9), "--epsilon"),
    (RunSettings(mode="quantum"), "--mode"),
])
def test_run_folder_checks_settings_itself(src, tmp_path, settings, option):
    with pytest.raises(InputError) as info:
        run_folder(src, settings, str(tmp_path / "r"))
    assert info.value.field == option
    with pytest.raises(InputError) as info:
        run_folder(src, FAST, str(tmp_path / "r"), workers=0)
    assert info.value.field == "--workers"


@pytest.mark.parametrize("argv,option", [
    (["reference", scene_path("tiny2d"), "--method", "montecarlo", "--samples", "0"], "--samples"),
    (["reference", scene_path("tiny2d"), "--method", "montecarlo", "--samples", "-4"], "--samples"),
    (["render", scene_path("tiny2d"), "--epsilon", "nan"], "--epsilon"),
    (["render", scene_path("tiny2d"), "--epsilon", "0"], "--epsilon"),
    (["render", scene_path("tiny2d"), "--workers", "0"], "--workers"),
    (["render", scene_path("tiny2d"), "--estimator", "mc", "--epsilon", "1e-9"], "--epsilon"),
])
def test_reference_and_render_options_are_refused_before_any_work(tmp_path, argv, option):
    res = CliRunner().invoke(cli, argv + ["-o", str(tmp_path / "o"), "--quiet"] if argv[0] == "render"
                             else argv + ["-o", str(tmp_path / "o.npy")])
    assert res.exit_code == 2 and option in res.output, res.output
    assert not os.path.exists(tmp_path / "o") and not os.path.exists(tmp_path / "o.npy")


# 8. every file is read and checked before the first result -----------------------------------------

@pytest.mark.parametrize("workers", [1, 2])
def test_a_bad_qasm_file_is_found_before_any_result(src, tmp_path, workers):
    from qrmc.run.oracle_files import read_oracles
    _, entries = read_oracles(src)
    groups = {}
    for e in entries:
        groups.setdefault(e.key, e)
    last = list(groups.values())[-1]  # the last oracle the run would reach
    with open(last.path, "a") as fh:
        fh.write("\nthis is not qasm;\n")
    out = tmp_path / "r"
    with pytest.raises(InputError) as info:
        run_folder(src, FAST, str(out), workers=workers, accept_edited=True)
    assert last.file in str(info.value)
    assert not out.exists()  # not a single result, not even the folder


# 9. one error system --------------------------------------------------------------------------------

def test_bad_input_errors_are_input_errors_and_still_value_errors():
    from qiskit import QuantumCircuit

    from qrmc.reference import reference_lightmap
    from qrmc.report.images import save_lightmap_png
    from qrmc.run.grover import grover_power
    a = QuantumCircuit(1)
    for call in (lambda: grover_power(a, 0, -1),
                 lambda: save_lightmap_png(np.zeros((2, 2)), "/nonexistent/x.png"),
                 lambda: reference_lightmap(None, "nope")):
        with pytest.raises(InputError):
            call()
        with pytest.raises(ValueError):
            call()


def test_a_simulator_failure_mid_run_is_a_run_failure(src, tmp_path, monkeypatch):
    from qrmc.run.simulators import AerSimulatorBackend

    def broken(self, qc, objective):
        raise RuntimeError("device on fire")

    monkeypatch.setattr(AerSimulatorBackend, "probability", broken)
    with pytest.raises(RunFailure, match="device on fire") as info:
        run_folder(src, FAST, str(tmp_path / "r"))
    assert info.value.file.endswith(".qasm")
    res = CliRunner().invoke(cli, ["run", src, "-o", str(tmp_path / "r2"), "--quiet", "--estimator", "mc",
                                   "--max-oracle-calls", "100"])
    assert res.exit_code == 1 and "device on fire" in res.output and "Traceback" not in res.output


# 10. one atomic writer, one permission rule ---------------------------------------------------------

def test_every_writer_follows_one_permission_rule(src, tmp_path):
    from qrmc.files.atomic import write_text_atomic
    from qrmc.report.images import save_lightmap_png
    from qrmc.report.render import save_npy
    old = os.umask(0o027)
    try:
        out = tmp_path / "r"
        run_folder(src, FAST, str(out))
        png = save_lightmap_png(np.full((2, 2, 3), 0.5), tmp_path / "a.png").path
        npy = tmp_path / "a.npy"
        save_npy(str(npy), np.zeros(3))
        for p in (out / "run.json", out / "summary.json", out / "lightmap.npy", out / "lightmap_exact.npy", png, npy):
            assert os.stat(p).st_mode & 0o777 == 0o640, p  # 0666 & ~umask, like open()
        for p in (out / "run.json", out / "lightmap.npy", png, npy):
            os.chmod(p, 0o600)
        (out / "results.jsonl").write_text("")  # force the run to recompute and rewrite everything
        run_folder(src, FAST, str(out))
        save_lightmap_png(np.full((2, 2, 3), 0.5), png)
        save_npy(str(npy), np.ones(3))
        for p in (out / "run.json", out / "lightmap.npy", png, npy):
            assert os.stat(p).st_mode & 0o777 == 0o600, p  # a replaced file keeps its mode
    finally:
        os.umask(old)
    target = tmp_path / "target.txt"
    target.write_text("untouched")
    link = tmp_path / "link.txt"
    os.symlink(target, link)
    write_text_atomic(link, "new")
    assert target.read_text() == "untouched" and not os.path.islink(link) and link.read_text() == "new"


def test_the_atomic_writers_are_gone_from_their_old_homes():
    import ast

    import qrmc
    pkg = os.path.dirname(os.path.dirname(os.path.abspath(qrmc.__file__)))  # the qrmc under test
    for rel in ("qrmc/report/images.py", "qrmc/report/render.py", "qrmc/run/runner.py", "qrmc/run/counts.py",
                "qrmc/run/results.py"):
        tree = ast.parse(open(os.path.join(pkg, rel)).read())
        calls = {(n.func.value.id, n.func.attr) for n in ast.walk(tree) if isinstance(n, ast.Call)
                 and isinstance(n.func, ast.Attribute) and isinstance(n.func.value, ast.Name)}
        names = {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
        assert not ({("np", "save"), ("os", "replace"), ("tempfile", "mkstemp")} & calls), rel  # by hand
        assert not ({"_atomic", "_save_npy"} & names), rel


def _diluted_run(src, out):
    settings = RunSettings(epsilon=None, max_oracle_calls=2000, seed=1)  # chebae: diluted past its startup
    res = run_folder(src, settings, str(out))
    return settings, res, (out / "results.jsonl").read_text().splitlines()


def test_results_with_diluted_circuits_resume_and_tampered_ones_are_recomputed(src, tmp_path):
    out = tmp_path / "r"
    settings, first, lines = _diluted_run(src, out)
    rec = next(json.loads(line) for line in lines if any(len(c) == 5 for c in json.loads(line)["records"]))
    name, at = rec["file"], next(j for j, c in enumerate(rec["records"]) if len(c) == 5)
    again = run_folder(src, settings, str(out))
    assert again.simulations == 0 and not again.recomputed  # every scale read back exactly
    for field, bad in ((3, 1.0), (3, 0.0), (3, 1), (3, -0.5), (3, "0.9"), (4, 2), (4, True), (4, 0.0)):
        lines = (out / "results.jsonl").read_text().splitlines()
        i = next(j for j, line in enumerate(lines) if json.loads(line)["file"] == name)
        rec = json.loads(lines[i])
        rec["records"][at][field] = bad
        lines[i] = json.dumps(rec)
        (out / "results.jsonl").write_text("\n".join(lines) + "\n")
        assert name in run_folder(src, settings, str(out)).recomputed, (field, bad)


@given(st.lists(st.one_of(st.integers(-2, 40), st.floats(-1, 2), st.just(math.nan), st.booleans(), st.text(max_size=2)),
                min_size=0, max_size=6))
@hypothesis_settings(max_examples=500, deadline=None)
def test_a_circuit_record_is_accepted_only_in_one_of_its_two_shapes(record):
    from qrmc.run.results import _circuit_record

    def whole(x):
        return type(x) is int
    plain = len(record) >= 3 and all(map(whole, record[:3])) and record[0] >= 0 and record[1] >= 1 \
        and 0 <= record[2] <= record[1]
    expected = plain and (len(record) == 3 or len(record) == 5 and type(record[3]) is float
                          and 0 < record[3] < 1 and type(record[4]) is int and record[4] in (0, 1))
    assert _circuit_record(record) == expected
