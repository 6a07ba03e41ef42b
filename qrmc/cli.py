"""The `qrmc` command: the only place that prints or exits (exit codes: 0 ok, 1 failure, 2 bad input)."""

from __future__ import annotations

import json
import sys

import click

from qrmc import __version__
from .cli_types import KEY_VALUE, NON_NEGATIVE_INT, OPEN_UNIT, POSITIVE_INT
from .errors import EXIT_FAILURE, EXIT_INPUT, InputError, QrmcError

__all__ = ["main", "cli"]


class QrmcGroup(click.Group):
    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except QrmcError as exc:
            click.echo(f"qrmc: error: {exc}", err=True)
            ctx.exit(EXIT_INPUT if isinstance(exc, InputError) else EXIT_FAILURE)


# `run` and `render` share it; literal names and default, so the CLI does not import numpy
# (tests/estimators/test_soundness.py checks the default is DEFAULT_ESTIMATOR)
ESTIMATOR_OPTION = click.option(
    "--estimator", type=click.Choice(["chebae", "bae", "fae", "iqae", "mlae", "mc"]), default="chebae",
    show_default=True, help="chebae: Chebyshev-AE rule on a Bayesian posterior; bae: Bayesian adaptive-k; "
                            "fae, iqae, mlae; mc: classical Monte Carlo (docs/estimators.md).")
ESTIMATOR_OPTIONS_OPTION = click.option(
    "--estimator-option", "estimator_options", type=KEY_VALUE, multiple=True, metavar="KEY=VALUE",
    help="An option of the estimator, repeatable: e.g. shots=4 (chebae: 4 shots a round, fewer circuit "
         "runs) or interval=wilson (mc); the options and their ranges are in docs/estimators.md.")


def options_tuple(pairs) -> tuple:
    """--estimator-option pairs as RunSettings wants them, by name (check_settings refuses a name twice)."""
    return tuple(sorted(pairs, key=lambda pair: pair[0]))


@click.group(cls=QrmcGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="qrmc")
def cli():
    """Compile voxel scenes into quantum ray-marching oracles (OpenQASM 3) and estimate them.

    Exit status: 0 ok, 1 failure while running, 2 usage or bad input.

    \b
    Example:
      qrmc render scenes/room2d.yaml       # everything, with images and the error
      qrmc compile scenes/room2d.yaml      # only the QASM files
      qrmc stats qasm_out/room2d
    """


def _print_stats(stats: dict, out) -> None:
    s = stats["summary"]
    if not s.get("files"):
        click.echo("no oracles", file=out)
        return
    big = s["largest"]
    regs = ", ".join(f"{k}:{v}" for k, v in big["registers"].items())
    click.echo(f"scene {stats['scene']}: {s['files']} oracles ({stats['profile']}, {stats['target']})", file=out)
    click.echo(f"  largest oracle   {big['file']}: {big['qubits']} qubits [{regs}]", file=out)
    click.echo(f"    as emitted     depth {big['emitted']['depth']}, {big['emitted']['size']} gates "
               f"({', '.join(f'{k} {v}' for k, v in big['emitted']['ops'].items())})", file=out)
    click.echo(f"    in {{cx, u}}     depth {big['cx_u']['depth']}, {big['cx_u']['cx']} cx, "
               f"{big['cx_u']['u']} u", file=out)
    click.echo(f"  scene totals     {s['total_cx']} cx, {s['total_u']} u in {{cx, u}}; "
               f"{s['total_emitted_ops']} gates as emitted; widest {s['max_qubits']} qubits, "
               f"deepest {s['max_cx_u_depth']}", file=out)


@cli.command("compile")
@click.argument("scene", type=click.Path(dir_okay=False))
@click.option("-o", "--out", "out_dir", type=click.Path(file_okay=False),
              help="Output folder (default qasm_out/<scene name>/).")
@click.option("--profile", type=click.Choice(["compact", "portable"]), default="portable", show_default=True,
              help="compact keeps ctrl @ modifiers; portable decomposes to u3 and cx.")
@click.option("--target", type=click.Choice(["openqasm", "braket", "qasm2"]), default="openqasm",
              show_default=True, help="openqasm: OpenQASM 3 + stdgates.inc; braket: Amazon Braket's built-in "
              "gate names, no include; qasm2: OpenQASM 2.0 + qelib1.inc (docs/providers.md).")
@click.option("--table-dir", "table_dirs", multiple=True, type=click.Path(file_okay=False),
              help="Also allow `directions: {file: ...}` tables from this folder (default: only the scene's).")
@click.option("--shift", type=click.Choice(["march", "trace"]), default=None,
              help="Override the scene's shift: march (one table displacement per step) or trace (on to the next "
                   "surface: one step per bounce).")
@click.option("--walk", type=click.Choice(["coined", "history", "szegedy"]), default=None,
              help="Override the scene's walk: coined (thesis ch. 4, default), history (exact classical "
                   "value, any material), szegedy (thesis eqs. 6.6-6.8, compile-only).")
@click.option("--workers", type=POSITIVE_INT, default=1, show_default=True,
              help="Processes compiling pixels in parallel (the files are the same for any number).")
@click.option("--json", "as_json", is_flag=True, help="Print the statistics as JSON.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
@click.option("--evaluation", type=click.Choice(["quantum", "emulated"]), default=None,
              help="Camera scenes: full quantum walk or emulated sampled paths (default: by size).")
@click.option("--paths", type=int, default=None, help="Emulated evaluation: sampled paths per hit (default 32).")
def compile_cmd(scene, out_dir, profile, target, table_dirs, shift, walk, workers, as_json, quiet, evaluation,
                paths):
    """Compile SCENE (YAML) into one OpenQASM 3 oracle per pixel and channel.

    Writes DIR/px_<x>_<y>_<channel>.qasm, DIR/manifest.json and DIR/stats.json, all or nothing.
    DIR is replaced only if it is missing, empty or an earlier compile's output.

    \b
    Example:
      qrmc compile scenes/room2d.yaml -o qasm_out/room2d --profile portable
      qrmc compile scenes/room2d.yaml --shift trace -o qasm_out/room2d-trace
    """
    from qrmc.compile.compiler import compile_scene
    from .progress import TqdmProgress

    bar = TqdmProgress("compiling", enabled=not quiet and not as_json)
    try:
        result = compile_scene(scene, out_dir, profile=profile, target=target, progress=bar,
                               table_dirs=table_dirs, shift=shift, walk=walk, workers=workers,
                               evaluation=evaluation, paths=paths)
    finally:
        bar.close()
    for note in result.notes:
        click.echo(note, err=True)
    if as_json:
        click.echo(json.dumps({"out_dir": result.out_dir, "compile_seconds": result.seconds,
                               "removed_stale_staging": list(result.cleaned),
                               "summary": result.stats["summary"]}, indent=2))
        return
    for path in result.cleaned:
        click.echo(f"  removed          {path} (left by an interrupted compile)")
    _print_stats(result.stats, sys.stdout)
    click.echo(f"  wrote            {len(result.manifest['files'])} files to {result.out_dir}/ "
               f"in {result.seconds:.1f} s")
    for skip in result.manifest["skipped"]:
        click.echo(f"  skipped pixel    {skip['pixel']}: {skip['reason']}")


@cli.command("stats")
@click.argument("folder", type=click.Path(file_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print every file's statistics as JSON.")
def stats_cmd(folder, as_json):
    """Width, depth and gate counts of the oracles in FOLDER, as emitted and in {cx, u}.

    Uses FOLDER/stats.json when every file still matches its recorded hash; otherwise re-reads
    every QASM file and decomposes it with the Qiskit transpiler.

    \b
    Example:
      qrmc stats qasm_out/room2d --json
    """
    from qrmc.run.folder_stats import folder_stats

    stats = folder_stats(folder)
    if as_json:
        click.echo(json.dumps(stats, indent=2))
    else:
        _print_stats(stats, sys.stdout)


@cli.command("run")
@click.argument("folder", type=click.Path(file_okay=False))
@click.option("--mode", type=click.Choice(["exact", "circuit"]), default="exact", show_default=True,
              help="exact: one simulation of A, outcomes of Q^k A drawn from its exact distribution; "
                   "circuit: Q^k A run with shots in Aer, as hardware would.")
@ESTIMATOR_OPTION
@ESTIMATOR_OPTIONS_OPTION
@click.option("--epsilon", type=OPEN_UNIT, default=None, help="Target half-width of the confidence interval on a.")
@click.option("--max-oracle-calls", type=POSITIVE_INT, default=None,
              help="Budget of oracle calls per pixel and channel.")
@click.option("--confidence", type=OPEN_UNIT, default=0.95, show_default=True)
@click.option("--seed", type=NON_NEGATIVE_INT, default=0, show_default=True,
              help="Master seed; every pixel gets its own stream.")
@click.option("--noise", type=click.Path(dir_okay=False, exists=True), default=None,
              help="Aer noise model (JSON of NoiseModel.to_dict()); needs --mode circuit.")
@click.option("--from-scratch", is_flag=True,
              help="Circuit mode: run every Q^k A from |0...0> instead of continuing from the kept "
                   "statevector of a smaller k (same distribution, many times slower).")
@click.option("--workers", type=POSITIVE_INT, default=1, show_default=True, help="Processes, one oracle each.")
@click.option("--backend", type=click.Choice(["auto", "aer", "ddsim"]), default="auto", show_default=True,
              help="Simulator: Qiskit Aer statevector, MQT DDSim decision diagrams, or auto (ddsim from "
                   "16 qubits in exact mode, from 24 in circuit mode; docs/benchmarks.md).")
@click.option("--device", type=click.Choice(["auto", "cpu", "gpu"]), default="auto", show_default=True,
              help="Aer's device: auto takes a GPU where Aer reports one.")
@click.option("--executor", type=click.Choice(["local", "dask"]), default="local", show_default=True,
              help="local: this machine's process pool; dask: tasks on a Dask cluster (docs/distributed.md).")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Dask scheduler address (tcp://host:8786) for --executor dask; without it, a local cluster "
                   "of --workers processes.")
@click.option("-o", "--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Results folder (default FOLDER/run/).")
@click.option("--fresh", is_flag=True, help="Discard earlier results in the results folder.")
@click.option("--accept-edited", is_flag=True,
              help="Run QASM files whose sha256 differs from the manifest's (recorded in run.json).")
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def run_cmd(folder, mode, estimator, estimator_options, epsilon, max_oracle_calls, confidence, seed, noise,
            from_scratch, workers, backend, device, executor, scheduler, out_dir, fresh, accept_edited, as_json,
            quiet):
    """Simulate every oracle in FOLDER (a `qrmc compile` output) and estimate every pixel.

    Writes results.jsonl (one line per pixel and channel, appended as each finishes: a rerun resumes),
    lightmap.npy and summary.json.  With neither --epsilon nor --max-oracle-calls, --epsilon 0.01.

    \b
    Example:
      qrmc run qasm_out/room2d --estimator iqae --epsilon 0.005 --workers 2
      qrmc run qasm_out/room2d --mode circuit --epsilon 0.01 --workers 2
      qrmc run qasm_out/room2d --mode circuit --estimator-option shots=4
      qrmc run qasm_out/room2d --backend ddsim
      qrmc run qasm_out/room2d --executor dask --scheduler tcp://10.0.0.5:8786
    """
    from .progress import TqdmProgress
    from .run import RunSettings, run_folder
    from .run.preflight import check_settings

    if epsilon is None and max_oracle_calls is None:
        epsilon = 0.01
    settings = RunSettings(mode=mode, estimator=estimator, epsilon=epsilon, max_oracle_calls=max_oracle_calls,
                           confidence=confidence, seed=seed, noise=noise, reuse_states=not from_scratch,
                           backend=backend, device=device, estimator_options=options_tuple(estimator_options))
    check_settings(settings)
    bar = TqdmProgress("estimating", enabled=not quiet and not as_json)
    try:
        summary = run_folder(folder, settings, out_dir, workers=workers, fresh=fresh, accept_edited=accept_edited,
                             progress=bar, executor=executor, scheduler=scheduler)
    finally:
        bar.close()
    recs = summary.records
    calls = sum(r["oracle_calls"] for r in recs)
    errs = [r["estimate"] - r["exact_a"] for r in recs if r.get("exact_a") is not None]
    doc = {"out_dir": summary.out_dir, "files": len(recs), "simulations": summary.simulations,
           "resumed": summary.skipped, "seconds": summary.seconds, "oracle_calls": calls,
           "rmse_vs_exact_a": (sum(e * e for e in errs) / len(errs)) ** 0.5 if errs else None,
           "recomputed": summary.recomputed, "accepted_edits": list(summary.edited),
           "notes": sum(1 for r in recs if r.get("notes"))}
    if as_json:
        click.echo(json.dumps(doc, indent=2))
        return
    if summary.edited:
        click.echo(f"accepted {len(summary.edited)} edited file(s) whose sha256 differs from the manifest "
                   f"(recorded in run.json): {', '.join(summary.edited[:5])}{' ...' if len(summary.edited) > 5 else ''}")
    if summary.recomputed:
        reasons = sorted(set(summary.recomputed.values()))
        click.echo(f"recomputed {len(summary.recomputed)} earlier result(s) that could not be reused: "
                   f"{'; '.join(reasons[:3])}")
    click.echo(f"estimated {len(recs)} pixel-channels ({summary.simulations} simulations, "
               f"{summary.skipped} resumed) in {summary.seconds:.1f} s, {calls} oracle calls")
    if errs:
        click.echo(f"  RMSE of the estimated amplitudes against the exact simulated ones: {doc['rmse_vs_exact_a']:.3g}")
    noted = [r for r in recs if r.get("notes")]
    if noted:  # the estimator widened its interval (few calls) or has something else to say
        click.echo(f"  {len(noted)} estimate(s) carry a note in results.jsonl, e.g.: {noted[0]['notes'][0]}")
    click.echo(f"  results in {summary.out_dir}/ (results.jsonl, lightmap.npy, summary.json)")


@cli.command("grover")
@click.argument("folder", type=click.Path(file_okay=False))
@click.option("--powers", "-k", type=int, multiple=True, required=True,
              help="Grover power k (repeat: -k 0 -k 1 -k 2); each file is Q^k A.")
@click.option("-o", "--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Output folder (default FOLDER/grover/).")
@click.option("--profile", type=click.Choice(["compact", "portable"]), default="portable", show_default=True)
@click.option("--target", type=click.Choice(["openqasm", "braket", "qasm2"]), default=None,
              help="Dialect of the files (default: the compile folder's target).")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def grover_cmd(folder, powers, out_dir, profile, target, quiet):
    """Write Q^k A for every oracle in FOLDER as OpenQASM (3, or 2 with --target qasm2) for a provider.

    Q = A S0 A^dagger S_chi; each file measures the objective into c[0]. Feed the counts back with
    `qrmc estimate` (docs/providers.md gives the counts format).

    \b
    Example:
      qrmc grover qasm_out/tiny2d -k 0 -k 1 -k 2 -k 4 -o qasm_out/tiny2d-grover
    """
    import os

    from .progress import TqdmProgress
    from qrmc.run.grover_files import write_grover_powers

    out_dir = out_dir or os.path.join(folder, "grover")
    bar = TqdmProgress("writing", enabled=not quiet)
    try:
        doc = write_grover_powers(folder, powers, out_dir, profile=profile, target=target, progress=bar)
    finally:
        bar.close()
    click.echo(f"wrote {len(doc['files'])} circuits (powers {doc['powers']}) to {out_dir}/ with grover.json")


@cli.command("estimate")
@click.argument("folder", type=click.Path(file_okay=False))
@click.option("--counts", "counts_path", type=click.Path(dir_okay=False), required=True,
              help="Counts measured anywhere (format qrmc-counts/1, docs/providers.md).")
@click.option("--confidence", type=OPEN_UNIT, default=0.95, show_default=True)
@click.option("-o", "--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Output folder (default FOLDER/estimate/).")
@click.option("--json", "as_json", is_flag=True, help="Print the estimates as JSON.")
def estimate_cmd(folder, counts_path, confidence, out_dir, as_json):
    """Turn counts measured on any simulator or device into pixel estimates (maximum likelihood).

    \b
    Example:
      qrmc estimate qasm_out/tiny2d --counts counts.json
    """
    from qrmc.run.counts import estimate_folder

    doc = estimate_folder(folder, counts_path, out_dir, confidence)
    if as_json:
        click.echo(json.dumps(doc, indent=2))
        return
    click.echo(f"estimated {doc['estimated']} oracles ({doc['without_counts']} had no counts) -> "
               f"{doc['out_dir']}/estimates.jsonl, lightmap.npy")
    for warning in doc.get("warnings", []):
        click.echo(f"warning: {warning}")
    if doc["notes"]:
        click.echo(f"  {len(doc['notes'])} estimate(s) carry a note in estimates.jsonl, e.g.: {doc['notes'][0]}")


@cli.command("reference")
@click.argument("scene", type=click.Path(dir_okay=False))
@click.option("--method", type=click.Choice(["exponential", "montecarlo", "pathtrace"]), default="exponential",
              show_default=True,
              help="exponential: exact expectation over every branch; montecarlo: N sampled walks per pixel; "
                   "pathtrace: physical light transport (continuous directions, cosine Lambertian, B bounces).")
@click.option("--samples", type=POSITIVE_INT, default=1000, show_default=True,
              help="Paths per pixel (montecarlo, pathtrace).")
@click.option("--bounces", type=POSITIVE_INT, default=3, show_default=True, help="Bounces per path (pathtrace).")
@click.option("--lobe", type=click.Choice(["cosine", "uniform"]), default="cosine", show_default=True,
              help="Lambertian lobe (pathtrace): cosine is physical, uniform is the coined walk's.")
@click.option("--seed", type=NON_NEGATIVE_INT, default=0, show_default=True)
@click.option("--shift", type=click.Choice(["march", "trace"]), default=None,
              help="Override the scene's shift (exponential, montecarlo).")
@click.option("-o", "--out", "out_path", type=click.Path(dir_okay=False), default=None,
              help="Where to write the light map (.npy; default renders/<scene>/reference-<method>.npy).")
@click.option("--json", "as_json", is_flag=True, help="Print the light map as JSON.")
def reference_cmd(scene, method, samples, bounces, lobe, seed, shift, out_path, as_json):
    """Classical reference light map of SCENE, same discretization as the quantum walk
    (a camera scene: its camera image, H x W x 3, exponential or pathtrace method).

    \b
    Example:
      qrmc reference scenes/room2d.yaml --method montecarlo --samples 10000 --json
      qrmc reference scenes/room2d.yaml --method pathtrace --bounces 3 --samples 20000
    """
    import os

    import numpy as np

    from .reference import reference_lightmap
    from qrmc.report.render import save_npy
    from qrmc.compile.scene.loader import load_scene, with_shift
    from qrmc.compile.walk.walk_model import build_walk
    from qrmc.compile.validate import check_walks

    model = build_walk(with_shift(load_scene(scene), shift))
    check_walks(model)  # the compiler's own check: the same InputError for a scene compile refuses
    kw = {"samples": samples, "seed": seed} if method != "exponential" else {}
    if method == "pathtrace":
        kw.update(bounces=bounces, lobe=lobe)
    if model.camera is not None:  # a camera image (H, W, 3): hits that share a voxel would collide in a map
        from qrmc.errors import InputError
        from qrmc.report.camera_render import reference_image

        if method == "montecarlo":
            raise InputError("a camera scene's reference is its camera image, written for the exponential "
                             "and pathtrace methods only (not yet montecarlo)", field="--method")
        if method == "pathtrace":
            from .reference.pathtrace_camera import pathtrace_camera_image

            values, stderr = pathtrace_camera_image(model, **kw)
        else:
            values = reference_image(model)
            stderr = np.zeros_like(values)
    else:
        values, stderr = reference_lightmap(model, method, **kw)
    out_path = out_path or os.path.join("renders", model.scene.name, f"reference-{method}.npy")
    os.makedirs(os.path.dirname(os.path.abspath(out_path)), exist_ok=True)
    save_npy(out_path, values)
    if as_json:
        click.echo(json.dumps({"scene": model.scene.name, "method": method, "file": out_path,
                               "values": np.where(np.isfinite(values), values, None).tolist(),
                               "stderr": np.where(np.isfinite(stderr), stderr, None).tolist()}))
        return
    finite = values[np.isfinite(values)]
    what = (f"{values.shape[1]}x{values.shape[0]} camera image" if model.camera is not None
            else f"{len(model.pixels)} pixels")
    click.echo(f"{method} reference of {model.scene.name}: {what}, values "
               f"{finite.min():.4g}..{finite.max():.4g}; wrote {out_path}")


@cli.command("render")
@click.argument("scene", type=click.Path(dir_okay=False))
@click.option("-o", "--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Output folder (default renders/<scene name>/).")
@click.option("--mode", type=click.Choice(["exact", "circuit"]), default="exact", show_default=True)
@ESTIMATOR_OPTION
@ESTIMATOR_OPTIONS_OPTION
@click.option("--epsilon", type=OPEN_UNIT, default=0.005, show_default=True, help="Target CI half-width on a.")
@click.option("--seed", type=NON_NEGATIVE_INT, default=0, show_default=True)
@click.option("--workers", type=POSITIVE_INT, default=2, show_default=True)
@click.option("--fresh", is_flag=True, help="Discard earlier results instead of resuming.")
@click.option("--shift", type=click.Choice(["march", "trace"]), default=None,
              help="Override the scene's shift (trace: one walk step per bounce).")
@click.option("--walk", type=click.Choice(["coined", "history", "szegedy"]), default=None,
              help="Override the scene's walk: coined (thesis ch. 4, default), history (exact classical "
                   "value, any material), szegedy (thesis eqs. 6.6-6.8, compile-only).")
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON.")
@click.option("--quiet", is_flag=True, help="No progress bars.")
@click.option("--evaluation", type=click.Choice(["quantum", "emulated"]), default=None,
              help="Camera scenes: full quantum walk or emulated sampled paths (default: by size).")
@click.option("--paths", type=int, default=None, help="Emulated evaluation: sampled paths per hit (default 32).")
def render_cmd(scene, out_dir, mode, estimator, estimator_options, epsilon, seed, workers, fresh, shift, walk,
               as_json, quiet, evaluation, paths):
    """Compile, simulate, estimate and picture SCENE, with its error against the exact reference.

    \b
    Example:
      qrmc render scenes/room2d.yaml
      qrmc render scenes/room2d.yaml --shift trace -o renders/room2d-trace
    """
    from .progress import TqdmProgress
    from qrmc.report.render import render_scene
    from .run import RunSettings

    from .run.preflight import check_settings

    settings = RunSettings(mode=mode, estimator=estimator, epsilon=epsilon, seed=seed,
                           estimator_options=options_tuple(estimator_options))
    check_settings(settings)  # before the compile: bad options cost no work
    bars = [TqdmProgress(d, enabled=not quiet and not as_json) for d in ("compiling", "estimating")]
    try:
        res = render_scene(scene, out_dir, settings=settings, workers=workers, fresh=fresh, shift=shift,
                           compile_progress=bars[0], run_progress=bars[1], walk=walk, evaluation=evaluation,
                           paths=paths)
    finally:
        for b in bars:
            b.close()
    s = res.summary
    if as_json:
        click.echo(json.dumps(s, indent=2))
        return
    if "camera_pixels" in s:
        _print_camera_summary(s, mode, estimator, epsilon)
        return
    big = s["largest_oracle"]
    err, ex = s["error_vs_reference"], s["exact_quantum_vs_reference"]
    w = s["wall_seconds"]
    click.echo(f"{s['scene']} ({s['walk']} walk): {s['pixels']} pixels x 3 channels = {s['oracles']} oracles "
               f"({s['simulations']} distinct simulations)")
    click.echo(f"  largest oracle   {big['qubits']} qubits, depth {big['depth']}, {big['cx']} CX in {{cx, u}}")
    click.echo(f"  estimation       {mode} mode, {estimator}, epsilon {epsilon}: {s['oracle_calls']} oracle calls")
    click.echo(f"  wall time        {w['total']:.1f} s (compile {w['compile']:.1f} s, run {w['run']:.1f} s)")
    click.echo("  RMSE vs exponential reference   " + ", ".join(
        f"{c} {err[c]['rmse']:.4f}" for c in "rgb") + f"  (max |err| {err['all']['max']:.4f})")
    if ex is not None:
        click.echo("  exact quantum value vs reference " + ", ".join(
            f"{c} {ex[c]['rmse']:.3g}" for c in "rgb") + f"  (walk interference; max {ex['all']['max']:.3g})")
    for name, path in s["images"].items():
        click.echo(f"  {name:<16} {path}")


def _print_camera_summary(s, mode, estimator, epsilon) -> None:
    big, w, err = s["largest_oracle"], s["wall_seconds"], s["error_vs_reference"]
    for note in s["notes"]:
        click.echo(note)
    click.echo(f"{s['scene']}: {s['resolution'][0]}x{s['resolution'][1]} camera pixels "
               f"(supersample {s['supersample']}), {s['hits']} distinct hits, {s['oracles']} oracles "
               f"({s['simulations']} distinct simulations)")
    click.echo(f"  largest oracle   {big['qubits']} qubits, depth {big['depth']}, {big['cx']} CX in {{cx, u}}")
    click.echo(f"  estimation       {mode} mode, {estimator}, epsilon {epsilon}: {s['oracle_calls']} oracle calls")
    click.echo(f"  wall time        {w['total']:.1f} s (compile {w['compile']:.1f} s, run {w['run']:.1f} s)")
    click.echo("  RMSE vs exponential reference (full walk)   " + ", ".join(
        f"{c} {err[c]['rmse']:.4f}" for c in "rgb") + f"  (max |err| {err['all']['max']:.4f})")
    ex = s["exact_oracle_vs_reference"]
    if ex is not None:
        click.echo("  exact oracle values vs reference            " + ", ".join(
            f"{c} {ex[c]['rmse']:.4f}" for c in "rgb") + f"  (max {ex['all']['max']:.4f})")
    for name, path in s["images"].items():
        click.echo(f"  {name:<16} {path}")


def main(argv=None) -> int:
    try:
        cli.main(args=argv, prog_name="qrmc", standalone_mode=True)
    except SystemExit as exc:
        return int(exc.code or 0)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
