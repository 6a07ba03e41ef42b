"""`qrmc estimate --counts` refuses what it cannot read and warns when no amplitude explains the counts."""

import json
import math
import os

import numpy as np
import pytest
from click.testing import CliRunner

from conftest import scene_path
from qrmc.cli import cli
from qrmc.compile.compiler import compile_scene
from qrmc.errors import InputError
from qrmc.run.counts import FIT_ALPHA, estimate_folder


@pytest.fixture(scope="module")
def one(tmp_path_factory):
    base = tmp_path_factory.mktemp("c")
    (base / "one.yaml").write_text(open(scene_path("tiny2d")).read() + "pixels: {cells: [[1, 1]]}\n")
    compile_scene(str(base / "one.yaml"), str(base / "one"))
    return str(base / "one")


def first_file(folder):
    return json.load(open(os.path.join(folder, "manifest.json")))["files"][0]["file"]


def write(tmp_path, text, name="c.json"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def doc(entries):
    return json.dumps({"format": "qrmc-counts/1", "counts": entries})


@pytest.mark.parametrize("make,field", [
    (lambda f: doc([{"file": [f], "k": 0, "counts": {"0": 1}}]), "counts[0].file"),
    (lambda f: doc([{"file": {"x": f}, "k": 0, "counts": {"0": 1}}]), "counts[0].file"),
    (lambda f: doc([{"file": f, "k": 0, "counts": {"0": 1, "1": 10**400}}]), "counts[0].counts.1"),
    (lambda f: doc([{"file": f, "k": 10**15, "counts": {"0": 1}}]), "counts[0].k"),
    (lambda f: doc([{"file": f, "k": 0, "counts": {"0": 1.5}}]), "counts[0].counts.0"),
    (lambda f: doc([{"file": f, "k": 0, "counts": []}]), "counts[0].counts"),
    (lambda f: doc([[f, 0]]), "counts[0]"),
])
def test_counts_of_the_wrong_kind_are_refused(one, tmp_path, make, field):
    path = write(tmp_path, make(first_file(one)))
    out = tmp_path / "e"
    with pytest.raises(InputError) as info:
        estimate_folder(one, path, str(out))
    assert info.value.field == field and info.value.file == path
    res = CliRunner().invoke(cli, ["estimate", one, "--counts", path, "-o", str(out)])
    assert res.exit_code == 2 and "c.json" in res.output and "Traceback" not in res.output
    assert not out.exists()
    assert len(str(info.value)) < 400  # a 400-digit count is not echoed whole


@pytest.mark.parametrize("text", ["[" * 100_000 + "]" * 100_000, '{"format": "qrmc-counts/1", "counts": NaN}',
                                  "\xff\xfe", ""])
def test_unparseable_counts_name_the_file(one, tmp_path, text):
    path = write(tmp_path, text)
    res = CliRunner().invoke(cli, ["estimate", one, "--counts", path, "-o", str(tmp_path / "e")])
    assert res.exit_code == 2 and "c.json" in res.output and "Traceback" not in res.output


def test_devices_fifos_and_folders_are_not_read(one, tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    for path in ("/dev/zero", str(fifo), str(tmp_path)):
        res = CliRunner().invoke(cli, ["estimate", one, "--counts", path, "-o", str(tmp_path / "e")])
        assert res.exit_code == 2 and ("regular file" in res.output or "is a directory" in res.output), res.output
        assert path in res.output and "Traceback" not in res.output


@pytest.mark.parametrize("value", ["0", "1", "1.5", "nan", "-0.2"])
def test_estimate_confidence_is_checked(one, tmp_path, value):
    path = write(tmp_path, doc([{"file": first_file(one), "k": 0, "counts": {"0": 5, "1": 5}}]))
    res = CliRunner().invoke(cli, ["estimate", one, "--counts", path, "--confidence", value,
                                   "-o", str(tmp_path / "e")])
    assert res.exit_code == 2 and "--confidence" in res.output
    with pytest.raises(InputError):
        estimate_folder(one, path, str(tmp_path / "e"), confidence=float(value))


def _deviance(records, a):
    """Independent G statistic: per-k binomial log-likelihood ratio, fitted p against observed."""
    theta = math.asin(math.sqrt(a))
    g = 0.0
    for k, m, h in records:
        p = math.sin((2 * k + 1) * theta) ** 2
        for obs, q in ((h, p), (m - h, 1 - p)):
            if obs:
                g += 2 * obs * math.log(obs / (m * q))
    return g


def test_counts_no_amplitude_explains_get_a_warning(one, tmp_path):
    name = first_file(one)
    path = write(tmp_path, doc([{"file": name, "k": 0, "counts": {"1": 100}},
                                {"file": name, "k": 1, "counts": {"0": 100}}]))
    res = CliRunner().invoke(cli, ["estimate", one, "--counts", path, "-o", str(tmp_path / "e")])
    assert res.exit_code == 0 and "warning:" in res.output and "no single amplitude" in res.output
    rec = json.loads(open(tmp_path / "e" / "estimates.jsonl").readline())
    assert "warning" in rec and rec["fit"]["df"] == 1 and rec["fit"]["p_value"] < FIT_ALPHA
    assert rec["fit"]["deviance"] == pytest.approx(_deviance([(0, 100, 100), (1, 100, 0)], rec["estimate"]),
                                                   rel=1e-6)


def test_counts_at_one_power_that_alias_carry_the_mode_note(one, tmp_path):
    # n = 3 at p = 1/2 alone: a = sin²(π/12), 1/2 and sin²(5π/12) explain the counts equally.
    name = first_file(one)
    path = write(tmp_path, doc([{"file": name, "k": 1, "counts": {"0": 10, "1": 10}}]))
    res = CliRunner().invoke(cli, ["estimate", one, "--counts", path, "-o", str(tmp_path / "e")])
    assert res.exit_code == 0 and "carry a note" in res.output and "separate modes" in res.output
    rec = json.loads(open(tmp_path / "e" / "estimates.jsonl").readline())
    assert "3 separate modes" in rec["notes"][0] and "warning" not in rec
    # With the power-0 counts that pin a down there is one mode, and no note.
    path = write(tmp_path, doc([{"file": name, "k": 0, "counts": {"0": 150, "1": 150}},
                                {"file": name, "k": 1, "counts": {"0": 10, "1": 10}}]), "d.json")
    out = estimate_folder(one, path, str(tmp_path / "f"))
    assert out["notes"] == [] and "notes" not in out["records"][0]


def test_consistent_counts_fit_without_a_warning(one, tmp_path):
    name = first_file(one)
    rng = np.random.default_rng(7)
    theta = math.asin(math.sqrt(0.3))
    entries, recs = [], []
    for k in (0, 1, 2, 4):
        ones = int(rng.binomial(500, math.sin((2 * k + 1) * theta) ** 2))
        entries.append({"file": name, "k": k, "counts": {"0": 500 - ones, "1": ones}})
        recs.append((k, 500, ones))
    out = estimate_folder(one, write(tmp_path, doc(entries)), str(tmp_path / "e"))
    rec = out["records"][0]
    assert not out["warnings"] and "warning" not in rec
    assert rec["fit"]["df"] == 3 and rec["fit"]["p_value"] > FIT_ALPHA
    assert rec["fit"]["deviance"] == pytest.approx(_deviance(recs, rec["estimate"]), rel=1e-6, abs=1e-9)
