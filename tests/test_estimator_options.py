"""`--estimator-option KEY=VALUE`: reaches the estimator, is recorded, refuses what the estimator would not take,
and a resume never mixes results of other options."""

import json
import math

import click
import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import scene_path
from qrmc.cli import cli
from qrmc.cli_types import KEY_VALUE
from qrmc.compile.compiler import compile_scene
from qrmc.errors import InputError
from qrmc.run import RunSettings, run_folder
from qrmc.run.estimators import Budget, ExactSampler, make_estimator


@pytest.fixture(scope="module")
def src(tmp_path_factory):
    base = tmp_path_factory.mktemp("opts")
    (base / "one.yaml").write_text(open(scene_path("tiny2d")).read() + "pixels: {cells: [[1, 1]]}\n")
    compile_scene(str(base / "one.yaml"), str(base / "one"), profile="compact")
    return str(base / "one")


def _run(*args):
    return CliRunner().invoke(cli, ["run", *args, "--quiet"])


def test_an_option_reaches_the_estimator_and_is_recorded(src, tmp_path):
    out = tmp_path / "r"
    res = _run(src, "-o", str(out), "--max-oracle-calls", "400", "--estimator-option", "shots=4")
    assert res.exit_code == 0, res.output
    recs = [json.loads(line) for line in open(out / "results.jsonl")]
    assert json.load(open(out / "run.json"))["settings"]["estimator_options"] == {"shots": 4}
    live = [r for r in recs if r["records"] and r["exact_a"] is not None]
    assert live
    for r in live:
        assert r["estimator_options"] == {"shots": 4}
        # All but the last round (the calls left may not buy 4) are 4 shots: the default takes 1.
        assert {rec[1] for rec in r["records"][:-1]} == {4}
    # The same estimator built by hand on the runner's stream (exact mode, pixel index 0) gives
    # the same circuits.
    first = recs[0]
    stream = np.random.SeedSequence(0, spawn_key=(0,))
    est = make_estimator("chebae", shots=4).estimate(ExactSampler(first["exact_a"], stream),
                                                     Budget(epsilon=None, max_oracle_calls=400))
    assert [list(r) for r in est.records] == first["records"]


def test_a_resume_with_other_options_is_refused_and_leaves_the_results(src, tmp_path):
    out = tmp_path / "r"
    assert _run(src, "-o", str(out), "--max-oracle-calls", "300", "--estimator-option", "shots=2").exit_code == 0
    before = (out / "results.jsonl").read_bytes()
    for extra in ([], ["--estimator-option", "shots=3"]):
        res = _run(src, "-o", str(out), "--max-oracle-calls", "300", *extra)
        assert res.exit_code == 2 and "estimator_options" in res.output and "Traceback" not in res.output
        assert (out / "results.jsonl").read_bytes() == before
    # The same options resume: nothing recomputed.
    again = run_folder(src, RunSettings(epsilon=None, max_oracle_calls=300, estimator_options=(("shots", 2),)),
                       str(out))
    assert again.simulations == 0 and not again.recomputed


@pytest.mark.parametrize("name, args, options", [
    ("chebae", ["check=null", "gap=0.25"], (("check", None), ("gap", 0.25))),
    ("mc", ["interval=wilson"], (("interval", "wilson"),)),
])
def test_none_float_and_string_options_survive_run_json_and_resume(src, tmp_path, name, args, options):
    out = tmp_path / "r"
    flags = [x for a in args for x in ("--estimator-option", a)]
    res = _run(src, "-o", str(out), "--estimator", name, "--max-oracle-calls", "200", *flags)
    assert res.exit_code == 0, res.output
    assert json.load(open(out / "run.json"))["settings"]["estimator_options"] == dict(options)
    again = run_folder(src, RunSettings(estimator=name, epsilon=None, max_oracle_calls=200,
                                        estimator_options=options), str(out))
    assert again.simulations == 0 and not again.recomputed


def test_a_record_made_with_other_options_is_recomputed(src, tmp_path):
    out = tmp_path / "r"
    opts = RunSettings(epsilon=None, max_oracle_calls=300, estimator_options=(("shots", 2),))
    run_folder(src, opts, str(out))
    lines = (out / "results.jsonl").read_text().splitlines()
    rec = json.loads(lines[0])
    rec["estimator_options"] = {"shots": 5}
    lines[0] = json.dumps(rec)
    (out / "results.jsonl").write_text("\n".join(lines) + "\n")
    res = run_folder(src, opts, str(out))
    assert res.recomputed == {rec["file"]: "made with other estimator options"}


def test_a_run_without_options_writes_no_options_field(src, tmp_path):
    # run.json of runs before the option resumes: its settings have no estimator_options key.
    out = tmp_path / "r"
    run_folder(src, RunSettings(estimator="mc", epsilon=None, max_oracle_calls=100), str(out))
    assert "estimator_options" not in json.load(open(out / "run.json"))["settings"]
    assert all("estimator_options" not in json.loads(line) for line in open(out / "results.jsonl"))


@pytest.mark.parametrize("args, said", [
    (["--estimator-option", "shots"], "KEY=VALUE"),
    (["--estimator-option", "=4"], "KEY=VALUE"),
    (["--estimator-option", "shots=nan"], "finite"),
    (["--estimator-option", "shots=inf"], "finite"),
    (["--estimator-option", "shots=0"], "shots >= 1"),
    (["--estimator-option", "shots=1.5"], "expected int"),
    (["--estimator-option", "alias_risk=2"], "alias_risk"),
    (["--estimator-option", "alias_risk=x"], "expected float"),
    (["--estimator-option", "colour=red"], "has no option 'colour'"),
    (["--estimator", "mc", "--estimator-option", "shots=4"], "mc has no option 'shots'"),
    (["--estimator", "mc", "--estimator-option", "interval=exact"], "interval"),
    (["--estimator-option", "shots=4", "--estimator-option", "shots=2"], "more than once"),
    (["--estimator-option", "shots=4", "--estimator-option", "shots=x"], "more than once"),  # values of two types
    (["--estimator-option", "shots=100000000"], "at most 10,000,000"),
    (["--estimator-option", "gap=1" + "0" * 400], "at most 10,000,000"),  # not an OverflowError
])
def test_bad_options_are_refused_before_any_work(src, tmp_path, args, said):
    out = tmp_path / "r"
    res = _run(src, "-o", str(out), "--max-oracle-calls", "100", *args)
    assert res.exit_code == 2 and "--estimator-option" in res.output and said in res.output, res.output
    assert "Traceback" not in res.output and not out.exists()


def test_render_refuses_a_bad_option_before_compiling(tmp_path):
    out = tmp_path / "o"
    res = CliRunner().invoke(cli, ["render", scene_path("tiny2d"), "-o", str(out), "--quiet",
                                   "--estimator-option", "colour=red"])
    assert res.exit_code == 2 and "has no option 'colour'" in res.output and not out.exists()


def test_run_folder_checks_options_itself(src, tmp_path):
    for options in ((("shots", 0),), (("nope", 1),), ("shots=4",), (("shots", 2), ("shots", 3))):
        with pytest.raises(InputError) as info:
            run_folder(src, RunSettings(estimator_options=options), str(tmp_path / "r"))
        assert info.value.field == "--estimator-option"
    assert not (tmp_path / "r").exists()


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=30))
def test_key_value_reads_any_text_or_says_why_not(text):
    try:
        key, value = KEY_VALUE.convert(text, None, None)
    except click.BadParameter:
        return
    assert key.isidentifier() and "=" in text
    assert value is None or isinstance(value, (bool, int, str)) or math.isfinite(value)


@settings(max_examples=200, deadline=None)
@given(st.one_of(st.integers(-10**30, 10**30), st.floats(allow_nan=False, allow_infinity=False)))
def test_key_value_numbers_survive_exactly(x):
    key, value = KEY_VALUE.convert(f"check={x!r}", None, None)
    assert key == "check" and value == x and type(value) is type(x)


def test_results_of_another_design_are_recomputed_not_mixed(src, tmp_path):
    # chebae's design changed in the fourth, fifth, eighth, ninth, tenth and eleventh passes and mlae's in the sixth: a run folder
    # resumed after an upgrade must not mix its old results with the new design's.
    out = tmp_path / "r"
    opts = RunSettings(epsilon=None, max_oracle_calls=300)
    run_folder(src, opts, str(out))
    lines = (out / "results.jsonl").read_text().splitlines()
    recs = [json.loads(line) for line in lines]
    assert {r["estimator_design"] for r in recs} == {7}
    old, older, odd = dict(recs[0]), dict(recs[1]), dict(recs[2])
    old["estimator_design"] = 6  # the tenth pass' chebae
    del older["estimator_design"]  # written before the field existed: design 1
    odd["estimator_design"] = 7.0  # not a whole number as qrmc writes it
    lines[0], lines[1], lines[2] = json.dumps(old), json.dumps(older), json.dumps(odd)
    (out / "results.jsonl").write_text("\n".join(lines) + "\n")
    res = run_folder(src, opts, str(out))
    why = "made by another design of chebae (an earlier qrmc)"
    assert res.recomputed == {old["file"]: why, older["file"]: why, odd["file"]: why}
    again = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    assert {r["estimator_design"] for r in again} == {7} and len(again) == len(recs)


def test_an_estimator_of_design_1_resumes_results_written_before_the_field(src, tmp_path):
    out = tmp_path / "r"
    opts = RunSettings(estimator="bae", epsilon=None, max_oracle_calls=200)
    run_folder(src, opts, str(out))
    lines = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    for r in lines:
        del r["estimator_design"]
    (out / "results.jsonl").write_text("".join(json.dumps(r) + "\n" for r in lines))
    again = run_folder(src, opts, str(out))
    assert again.simulations == 0 and not again.recomputed
