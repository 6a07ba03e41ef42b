"""The `qrmc` command: the only place that prints or exits (exit codes: 0 ok, 1 failure, 2 bad input)."""

from __future__ import annotations

import json
import sys

import click

from qrmc import __version__
from .errors import EXIT_INPUT, QrmcError

__all__ = ["main", "cli"]


class QrmcGroup(click.Group):
    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except QrmcError as exc:
            click.echo(f"qrmc: error: {exc}", err=True)
            ctx.exit(exc.exit_code)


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
              help="compact keeps ctrl @ modifiers; portable decomposes to U and cx.")
@click.option("--target", type=click.Choice(["openqasm", "braket"]), default="openqasm", show_default=True,
              help="braket: Amazon Braket's built-in gate names, no stdgates include.")
@click.option("--json", "as_json", is_flag=True, help="Print the statistics as JSON.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
@click.option("--evaluation", type=click.Choice(["quantum", "emulated"]), default=None,
              help="Camera scenes: full quantum walk or emulated sampled paths (default: by size).")
@click.option("--paths", type=int, default=None, help="Emulated evaluation: sampled paths per hit (default 32).")
def compile_cmd(scene, out_dir, profile, target, as_json, quiet, evaluation, paths):
    """Compile SCENE (YAML) into one OpenQASM 3 oracle per pixel and channel.

    Writes DIR/px_<x>_<y>_<channel>.qasm, DIR/manifest.json and DIR/stats.json, all or nothing.

    \b
    Example:
      qrmc compile scenes/room2d.yaml -o qasm_out/room2d --profile portable
    """
    from qrmc.compile.compiler import compile_scene
    from .progress import TqdmProgress

    bar = TqdmProgress("compiling", enabled=not quiet and not as_json)
    try:
        result = compile_scene(scene, out_dir, profile=profile, target=target, progress=bar,
                               evaluation=evaluation, paths=paths)
    finally:
        bar.close()
    for note in result.notes:
        click.echo(note, err=True)
    if as_json:
        click.echo(json.dumps({"out_dir": result.out_dir, "compile_seconds": result.seconds,
                               "summary": result.stats["summary"]}, indent=2))
        return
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
@click.option("--estimator", type=click.Choice(["fae", "iqae", "mlae", "mc"]), default="iqae", show_default=True)
@click.option("--epsilon", type=float, default=None, help="Target half-width of the confidence interval on a.")
@click.option("--max-oracle-calls", type=int, default=None, help="Budget of oracle calls per pixel and channel.")
@click.option("--confidence", type=float, default=0.95, show_default=True)
@click.option("--seed", type=int, default=0, show_default=True, help="Master seed; every pixel gets its own stream.")
@click.option("--noise", type=click.Path(dir_okay=False, exists=True), default=None,
              help="Aer noise model (JSON of NoiseModel.to_dict()); needs --mode circuit.")
@click.option("--from-scratch", is_flag=True,
              help="Circuit mode: run every Q^k A from |0...0> instead of continuing from the kept "
                   "statevector of a smaller k (same distribution, many times slower).")
@click.option("--workers", type=int, default=1, show_default=True, help="Processes, one oracle each.")
@click.option("-o", "--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Results folder (default FOLDER/run/).")
@click.option("--fresh", is_flag=True, help="Discard earlier results in the results folder.")
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def run_cmd(folder, mode, estimator, epsilon, max_oracle_calls, confidence, seed, noise, from_scratch, workers,
            out_dir, fresh, as_json, quiet):
    """Simulate every oracle in FOLDER (a `qrmc compile` output) and estimate every pixel.

    Writes results.jsonl (one line per pixel and channel, appended as each finishes: a rerun resumes),
    lightmap.npy and summary.json.  With neither --epsilon nor --max-oracle-calls, --epsilon 0.01.

    \b
    Example:
      qrmc run qasm_out/room2d --estimator iqae --epsilon 0.005 --workers 2
      qrmc run qasm_out/room2d --mode circuit --epsilon 0.01 --workers 2
    """
    from .progress import TqdmProgress
    from .run import RunSettings, run_folder

    if epsilon is None and max_oracle_calls is None:
        epsilon = 0.01
    settings = RunSettings(mode=mode, estimator=estimator, epsilon=epsilon, max_oracle_calls=max_oracle_calls,
                           confidence=confidence, seed=seed, noise=noise, reuse_states=not from_scratch)
    bar = TqdmProgress("estimating", enabled=not quiet and not as_json)
    try:
        summary = run_folder(folder, settings, out_dir, workers=workers, fresh=fresh, progress=bar)
    finally:
        bar.close()
    recs = summary.records
    calls = sum(r["oracle_calls"] for r in recs)
    errs = [r["estimate"] - r["exact_a"] for r in recs if r.get("exact_a") is not None]
    doc = {"out_dir": summary.out_dir, "files": len(recs), "simulations": summary.simulations,
           "resumed": summary.skipped, "seconds": summary.seconds, "oracle_calls": calls,
           "rmse_vs_exact_a": (sum(e * e for e in errs) / len(errs)) ** 0.5 if errs else None}
    if as_json:
        click.echo(json.dumps(doc, indent=2))
        return
    click.echo(f"estimated {len(recs)} pixel-channels ({summary.simulations} simulations, "
               f"{summary.skipped} resumed) in {summary.seconds:.1f} s, {calls} oracle calls")
    if errs:
        click.echo(f"  RMSE of the estimated amplitudes against the exact simulated ones: {doc['rmse_vs_exact_a']:.3g}")
    click.echo(f"  results in {summary.out_dir}/ (results.jsonl, lightmap.npy, summary.json)")


@cli.command("grover")
@click.argument("folder", type=click.Path(file_okay=False))
@click.option("--powers", "-k", type=int, multiple=True, required=True,
              help="Grover power k (repeat: -k 0 -k 1 -k 2); each file is Q^k A.")
@click.option("-o", "--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Output folder (default FOLDER/grover/).")
@click.option("--profile", type=click.Choice(["compact", "portable"]), default="portable", show_default=True)
@click.option("--quiet", is_flag=True, help="No progress bar.")
def grover_cmd(folder, powers, out_dir, profile, quiet):
    """Write Q^k A for every oracle in FOLDER as OpenQASM 3, to run on any provider.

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
        doc = write_grover_powers(folder, powers, out_dir, profile=profile, progress=bar)
    finally:
        bar.close()
    click.echo(f"wrote {len(doc['files'])} circuits (powers {doc['powers']}) to {out_dir}/ with grover.json")


@cli.command("estimate")
@click.argument("folder", type=click.Path(file_okay=False))
@click.option("--counts", "counts_path", type=click.Path(dir_okay=False), required=True,
              help="Counts measured anywhere (format qrmc-counts/1, docs/providers.md).")
@click.option("--confidence", type=float, default=0.95, show_default=True)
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


@cli.command("reference")
@click.argument("scene", type=click.Path(dir_okay=False))
@click.option("--method", type=click.Choice(["exponential", "montecarlo"]), default="exponential", show_default=True,
              help="exponential: exact expectation over every branch; montecarlo: N sampled walks per pixel.")
@click.option("--samples", type=int, default=1000, show_default=True, help="Paths per pixel (montecarlo).")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("-o", "--out", "out_path", type=click.Path(dir_okay=False), default=None,
              help="Where to write the light map (.npy; default renders/<scene>/reference-<method>.npy).")
@click.option("--json", "as_json", is_flag=True, help="Print the light map as JSON.")
def reference_cmd(scene, method, samples, seed, out_path, as_json):
    """Classical reference light map of SCENE, same discretization as the quantum walk.

    \b
    Example:
      qrmc reference scenes/room2d.yaml --method montecarlo --samples 10000 --json
    """
    import os

    import numpy as np

    from .reference import reference_lightmap
    from qrmc.report.render import save_npy
    from qrmc.compile.scene.loader import load_scene
    from qrmc.compile.walk.walk_model import build_walk

    model = build_walk(load_scene(scene))
    kw = {"samples": samples, "seed": seed} if method == "montecarlo" else {}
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
    click.echo(f"{method} reference of {model.scene.name}: {len(model.pixels)} pixels, values "
               f"{finite.min():.4g}..{finite.max():.4g}; wrote {out_path}")


@cli.command("render")
@click.argument("scene", type=click.Path(dir_okay=False))
@click.option("-o", "--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Output folder (default renders/<scene name>/).")
@click.option("--mode", type=click.Choice(["exact", "circuit"]), default="exact", show_default=True)
@click.option("--estimator", type=click.Choice(["fae", "iqae", "mlae", "mc"]), default="iqae", show_default=True)
@click.option("--epsilon", type=float, default=0.005, show_default=True, help="Target CI half-width on a.")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--workers", type=int, default=2, show_default=True)
@click.option("--fresh", is_flag=True, help="Discard earlier results instead of resuming.")
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON.")
@click.option("--quiet", is_flag=True, help="No progress bars.")
@click.option("--evaluation", type=click.Choice(["quantum", "emulated"]), default=None,
              help="Camera scenes: full quantum walk or emulated sampled paths (default: by size).")
@click.option("--paths", type=int, default=None, help="Emulated evaluation: sampled paths per hit (default 32).")
def render_cmd(scene, out_dir, mode, estimator, epsilon, seed, workers, fresh, as_json, quiet, evaluation, paths):
    """Compile, simulate, estimate and picture SCENE, with its error against the exact reference.

    \b
    Example:
      qrmc render scenes/room2d.yaml
    """
    from .progress import TqdmProgress
    from qrmc.report.render import render_scene
    from .run import RunSettings

    settings = RunSettings(mode=mode, estimator=estimator, epsilon=epsilon, seed=seed)
    bars = [TqdmProgress(d, enabled=not quiet and not as_json) for d in ("compiling", "estimating")]
    try:
        res = render_scene(scene, out_dir, settings=settings, workers=workers, fresh=fresh,
                           compile_progress=bars[0], run_progress=bars[1], evaluation=evaluation, paths=paths)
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
    click.echo(f"{s['scene']}: {s['pixels']} pixels x 3 channels = {s['oracles']} oracles "
               f"({s['simulations']} distinct simulations)")
    click.echo(f"  largest oracle   {big['qubits']} qubits, depth {big['depth']}, {big['cx']} CX in {{cx, u}}")
    click.echo(f"  estimation       {mode} mode, {estimator}, epsilon {epsilon}: {s['oracle_calls']} oracle calls")
    click.echo(f"  wall time        {w['total']:.1f} s (compile {w['compile']:.1f} s, run {w['run']:.1f} s)")
    click.echo("  RMSE vs exponential reference   " + ", ".join(
        f"{c} {err[c]['rmse']:.4f}" for c in "rgb") + f"  (max |err| {err['all']['max']:.4f})")
    if ex is not None:
        click.echo("  exact quantum value vs reference " + ", ".join(
            f"{c} {ex[c]['rmse']:.4f}" for c in "rgb") + f"  (walk interference; max {ex['all']['max']:.4f})")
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
