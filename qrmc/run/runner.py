"""`qrmc run`: simulate every oracle in a compile folder and estimate every pixel and channel."""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

import numpy as np

from qrmc.errors import InputError, QrmcError, RunFailure
from .estimators import DEFAULT_ESTIMATOR, ESTIMATORS, Budget, make_estimator
from .executors import check_executor, make_executor
from qrmc.files.atomic import save_npy_atomic, sha256_file, write_json_atomic
from qrmc.files.manifest import MANIFEST_NAME
from .lock import LOCK_NAME, folder_lock
from .oracle_files import OracleEntry, load_oracle, read_oracles
from .preflight import check_results_folder, check_settings, check_workers, load_noise, parse_oracles
from .camera_image import camera_image
from .results import ResultLog, assemble_lightmap
from .samplers import CircuitSampler, ExactSampler, GroverCircuits
from .simulators import check_backend, choose_backend, make_simulator, worker_threads

__all__ = ["RunSettings", "run_folder", "check_group", "estimate_group", "RunSummary", "PARSED_KEPT"]


@dataclass(frozen=True)
class RunSettings:
    mode: str = "exact"
    estimator: str = DEFAULT_ESTIMATOR
    epsilon: float | None = 0.01
    max_oracle_calls: int | None = None
    confidence: float = 0.95
    seed: int = 0
    noise: str | None = None  # path of an Aer noise model (JSON of NoiseModel.to_dict())
    reuse_states: bool = True  # circuit mode, noiseless: continue Q^k A from the kept Q^j A state
    backend: str = "auto"  # aer | ddsim | auto (qrmc.run.simulators.choice: by qubit count)
    device: str = "auto"  # Aer's device: auto | cpu | gpu
    estimator_options: tuple = ()  # sorted (name, value) pairs for the estimator's constructor

    def to_dict(self) -> dict:
        doc = dict(self.__dict__)
        # Absent when empty, so run.json files of runs before the option still resume.
        options = doc.pop("estimator_options")
        if options:
            doc["estimator_options"] = dict(options)
        return doc


@dataclass(frozen=True)
class RunSummary:
    out_dir: str
    records: list
    seconds: float
    simulations: int
    skipped: int
    recomputed: dict = field(default_factory=dict)  # file -> why its old record was not reused
    edited: tuple = ()  # files run as they are now although their hash differs from the manifest's


_SIMULATORS: dict = {}  # one per backend, noise model, device and thread count, per process
# circuits parsed by check_group before the run (every file is checked before the first result), kept
# by the process that parsed them for its next groups; a group given to another worker is parsed
# again there.  Bounded, so a map of many oracles does not hold them all; Dask workers parse the text
# they are sent.
_PARSED: dict = {}
PARSED_KEPT = 256


def _simulator(noise_path, backend="aer", device="auto"):
    key = (noise_path, backend, device, worker_threads())
    if key not in _SIMULATORS:
        noise = load_noise(noise_path) if noise_path else None
        _SIMULATORS[key] = make_simulator(backend, noise_model=noise, device=device, threads=key[3])
    return _SIMULATORS[key]


def check_group(group: list[OracleEntry], settings: RunSettings) -> dict | None:
    """Parse a group's oracle before any result is written; the circuit is kept in this process for
    estimate_group.  A file that cannot be run gives its InputError's parts (raised by the caller:
    an exception raised in a pool worker does not always survive pickling back)."""
    try:
        oracle = load_oracle(group[0])
    except InputError as exc:
        return {"message": exc.message, "file": exc.file, "field": exc.field, "line": exc.line}
    if len(_PARSED) < PARSED_KEPT:
        _PARSED[group[0].path] = oracle
    return None


def estimate_group(group: list[OracleEntry], settings: RunSettings, oracle=None) -> list[dict]:
    """One oracle content, simulated once; each pixel sharing it gets its own estimate and stream.

    `oracle` is the parsed circuit of group[0] (parse_oracles); None reads it here.  A failure of
    the simulator or estimator is a RunFailure naming the file.
    """
    try:
        return _estimate_group(group, settings, oracle)
    except QrmcError:
        raise
    except Exception as exc:
        raise RunFailure(f"simulation failed: {type(exc).__name__}: {exc}", file=group[0].path) from exc


def _estimate_group(group, settings, oracle):
    backend = choose_backend(settings.backend, group[0].num_qubits, settings.noise is not None,
                             mode=settings.mode)
    sim = _simulator(settings.noise, backend, settings.device)
    t0 = time.perf_counter()
    if oracle is None:
        oracle = _PARSED.pop(group[0].path, None)
    oracle = sim.prepare(load_oracle(group[0]) if oracle is None else oracle)
    objective = group[0].objective
    exact_a = sim.probability(oracle, objective) if settings.noise is None else None
    setup = time.perf_counter() - t0
    budget = Budget(epsilon=settings.epsilon, max_oracle_calls=settings.max_oracle_calls,
                    confidence=settings.confidence)
    circuits = None
    if settings.mode == "circuit":
        circuits = GroverCircuits(sim, oracle, objective, reuse_states=settings.reuse_states)
    out = []
    for entry in group:
        t1 = time.perf_counter()
        stream = np.random.SeedSequence(settings.seed, spawn_key=(entry.index,))
        if settings.mode == "exact":
            sampler = ExactSampler(exact_a, stream)
        else:
            sampler = CircuitSampler(circuits, stream)
        est = make_estimator(settings.estimator, **dict(settings.estimator_options)).estimate(sampler, budget)
        scale, off = entry.value_scale, entry.value_offset
        out.append({
            "file": entry.file, "pixel": list(entry.pixel), "channel": entry.channel, "sha256": entry.sha256,
            "estimate": est.value, "ci": [est.ci_low, est.ci_high],
            "value": off + scale * est.value, "value_ci": [off + scale * est.ci_low, off + scale * est.ci_high],
            "exact_a": exact_a, "exact_value": None if exact_a is None else off + scale * exact_a,
            "oracle_calls": est.oracle_calls, "wall_seconds": time.perf_counter() - t1 + setup / len(group),
            "mode": settings.mode, "estimator": settings.estimator, "estimator_design": ESTIMATORS[settings.estimator].design,
            "records": [list(r) for r in est.records],
            **({"estimator_options": dict(settings.estimator_options)} if settings.estimator_options else {}),
            "notes": list(est.notes),
            "backend": backend,
        })
    return out


def run_folder(folder, settings: RunSettings, out_dir=None, *, workers: int = 1, fresh: bool = False,
               accept_edited: bool = False, progress=None, executor: str = "local",
               scheduler: str | None = None) -> RunSummary:
    """Simulate and estimate every oracle of a compile folder into out_dir (default FOLDER/run).

    Everything is checked before the first result is written: settings, the manifest, every file's
    hash, the results folder (locked against a second run) and every oracle still to run, parsed.
    """
    check_settings(settings)
    check_workers(workers)
    check_backend(settings.backend, settings.device, bool(settings.noise))
    check_executor(executor, workers=workers, scheduler=scheduler)
    start = time.perf_counter()
    manifest, entries = read_oracles(folder, accept_edited=accept_edited)
    folder = os.fspath(folder)
    default_out = out_dir is None
    out_dir = os.fspath(out_dir or os.path.join(folder, "run"))
    check_results_folder(folder, out_dir, default=default_out)
    created = not os.path.lexists(out_dir)
    os.makedirs(out_dir, exist_ok=True)
    try:
        with folder_lock(out_dir):
            return _run_locked(folder, manifest, entries, settings, out_dir, workers, fresh, progress, start,
                               executor, scheduler)
    except InputError:
        if created:  # refused before any result: leave nothing behind
            _remove_if_only_lock(out_dir)
        raise


def _remove_if_only_lock(out_dir) -> None:
    try:
        if os.listdir(out_dir) == [LOCK_NAME]:
            os.remove(os.path.join(out_dir, LOCK_NAME))
        os.rmdir(out_dir)
    except OSError:
        pass


def _run_locked(folder, manifest, entries, settings, out_dir, workers, fresh, progress, start, executor,
                scheduler) -> RunSummary:
    source = {"folder": os.path.abspath(folder), "scene_sha256": manifest["scene"].get("sha256"),
              "manifest_sha256": sha256_file(os.path.join(folder, MANIFEST_NAME))}
    log = ResultLog(out_dir, {"source": source["folder"], **settings.to_dict()}, entries, source=source,
                    fresh=fresh)
    todo = [e for e in entries if e.file not in log.done]
    groups: dict[str, list[OracleEntry]] = {}
    for e in todo:
        groups.setdefault(e.key, []).append(e)
    jobs = list(groups.values())

    def record(recs):
        for rec in recs:
            log.append(rec)
            if progress is not None:
                progress.advance()

    # every oracle is parsed before any result is written: a bad file stops the run there
    if executor != "local":  # the cluster's workers are sent text; check it here, before the cluster starts
        parse_oracles(jobs, workers=workers)
    _PARSED.clear()
    try:
        with make_executor(executor, workers=workers, scheduler=scheduler) as pool:
            if executor == "local":  # in the pool that runs them next, which keeps what it parsed
                for failed in pool.map(check_group, jobs, settings):
                    if failed is not None:
                        raise InputError(failed.pop("message"), **failed)
            edited = [e for e in entries if e.edited]
            log.commit([{"file": e.file, "manifest_sha256": e.manifest_sha256, "sha256": e.sha256}
                        for e in edited])
            if progress is not None:
                progress.start(len(todo))
            # one task per distinct oracle, results appended as each finishes
            for recs in pool.map(estimate_group, jobs, settings):
                record(recs)
    finally:
        _PARSED.clear()
    records = [log.done[e.file] for e in entries if e.file in log.done]
    size = manifest["scene"]["size"]
    try:
        if "camera" in manifest:  # camera_image.py: hits -> image
            save_npy_atomic(os.path.join(out_dir, "image.npy"), camera_image(manifest["camera"], records, "value"))
            if settings.noise is None:
                save_npy_atomic(os.path.join(out_dir, "image_exact.npy"),
                                camera_image(manifest["camera"], records, "exact_value"))
        else:
            save_npy_atomic(os.path.join(out_dir, "lightmap.npy"), assemble_lightmap(size, records, "value"))
            if settings.noise is None:
                save_npy_atomic(os.path.join(out_dir, "lightmap_exact.npy"),
                                assemble_lightmap(size, records, "exact_value"))
        seconds = time.perf_counter() - start
        write_json_atomic(os.path.join(out_dir, "summary.json"), {
            "files": len(records), "simulations": len(jobs), "resumed": len(entries) - len(todo),
            "recomputed": len(log.recomputed), "accepted_edits": [e.file for e in edited],
            "seconds": seconds, "oracle_calls": int(sum(r["oracle_calls"] for r in records)),
            **settings.to_dict()})
    except OSError as exc:
        raise RunFailure(f"cannot write results: {exc}", file=out_dir) from None
    return RunSummary(out_dir, records, seconds, len(jobs), len(entries) - len(todo), dict(log.recomputed),
                      tuple(e.file for e in edited))
