"""`qrmc run`: simulate every oracle in a compile folder and estimate every pixel and channel."""

from __future__ import annotations

import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass

import numpy as np

from qrmc.errors import InputError
from .estimators import Budget, make_estimator
from qrmc.files.atomic import write_json_atomic
from .oracle_files import OracleEntry, load_oracle, read_oracles
from .camera_image import camera_image
from .results import ResultLog, assemble_lightmap
from .samplers import MODES, CircuitSampler, ExactSampler, GroverCircuits

__all__ = ["RunSettings", "run_folder", "estimate_group", "RunSummary"]


@dataclass(frozen=True)
class RunSettings:
    mode: str = "exact"
    estimator: str = "iqae"
    epsilon: float | None = 0.01
    max_oracle_calls: int | None = None
    confidence: float = 0.95
    seed: int = 0
    noise: str | None = None  # path of an Aer noise model (JSON of NoiseModel.to_dict())
    reuse_states: bool = True  # circuit mode, noiseless: continue Q^k A from the kept Q^j A state

    def to_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass(frozen=True)
class RunSummary:
    out_dir: str
    records: list
    seconds: float
    simulations: int
    skipped: int


_SIMULATORS: dict = {}  # one per noise model and process


def _load_noise(path):
    """An Aer NoiseModel from the JSON of NoiseModel.to_dict(); InputError naming the file if not."""
    import json
    from qiskit_aer.noise import NoiseModel
    try:
        with open(path, encoding="utf-8") as fh:
            return NoiseModel.from_dict(json.load(fh))
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise InputError(f"not an Aer noise model (NoiseModel.to_dict() JSON): {exc}", file=path) from None


def _simulator(noise_path):
    if noise_path not in _SIMULATORS:
        from .simulators import AerSimulatorBackend
        noise = _load_noise(noise_path) if noise_path else None
        _SIMULATORS[noise_path] = AerSimulatorBackend(noise_model=noise)
    return _SIMULATORS[noise_path]


def estimate_group(group: list[OracleEntry], settings: RunSettings) -> list[dict]:
    """One oracle content, simulated once; each pixel sharing it gets its own estimate and stream."""
    sim = _simulator(settings.noise)
    t0 = time.perf_counter()
    oracle = sim.prepare(load_oracle(group[0]))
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
        est = make_estimator(settings.estimator).estimate(sampler, budget)
        scale, off = entry.value_scale, entry.value_offset
        out.append({
            "file": entry.file, "pixel": list(entry.pixel), "channel": entry.channel,
            "estimate": est.value, "ci": [est.ci_low, est.ci_high],
            "value": off + scale * est.value, "value_ci": [off + scale * est.ci_low, off + scale * est.ci_high],
            "exact_a": exact_a, "exact_value": None if exact_a is None else off + scale * exact_a,
            "oracle_calls": est.oracle_calls, "wall_seconds": time.perf_counter() - t1 + setup / len(group),
            "mode": settings.mode, "estimator": settings.estimator, "records": [list(r) for r in est.records],
        })
    return out


def run_folder(folder, settings: RunSettings, out_dir=None, *, workers: int = 1, fresh: bool = False,
               progress=None) -> RunSummary:
    if settings.mode not in MODES:
        raise InputError(f"unknown mode '{settings.mode}'; expected one of {', '.join(MODES)}", field="--mode")
    if settings.noise and settings.mode != "circuit":
        raise InputError("a noise model needs --mode circuit", field="--noise")
    if not settings.reuse_states and settings.mode != "circuit":
        raise InputError("running circuits from scratch needs --mode circuit", field="--from-scratch")
    if settings.noise:
        _load_noise(settings.noise)
    make_estimator(settings.estimator)  # unknown names fail before any work
    Budget(epsilon=settings.epsilon, max_oracle_calls=settings.max_oracle_calls, confidence=settings.confidence)
    start = time.perf_counter()
    manifest, entries = read_oracles(folder)
    out_dir = os.fspath(out_dir or os.path.join(os.fspath(folder), "run"))
    log = ResultLog(out_dir, {"source": os.path.abspath(os.fspath(folder)), **settings.to_dict()}, fresh=fresh)
    todo = [e for e in entries if e.file not in log.done]
    groups: dict[str, list[OracleEntry]] = {}
    for e in todo:
        groups.setdefault(e.key, []).append(e)
    if progress is not None:
        progress.start(len(todo))
    jobs = list(groups.values())
    if workers <= 1 or len(jobs) <= 1:
        for group in jobs:
            for rec in estimate_group(group, settings):
                log.append(rec)
                if progress is not None:
                    progress.advance()
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = [pool.submit(estimate_group, g, settings) for g in jobs]
            try:
                for fut in as_completed(futures):
                    for rec in fut.result():
                        log.append(rec)
                        if progress is not None:
                            progress.advance()
            except BaseException:
                for f in futures:
                    f.cancel()
                raise
    records = [log.done[e.file] for e in entries if e.file in log.done]
    size = manifest["scene"]["size"]
    if "camera" in manifest:  # camera_image.py: hits -> image
        _save_npy(os.path.join(out_dir, "image.npy"), camera_image(manifest["camera"], records, "value"))
        if settings.noise is None:
            _save_npy(os.path.join(out_dir, "image_exact.npy"),
                      camera_image(manifest["camera"], records, "exact_value"))
    else:
        _save_npy(os.path.join(out_dir, "lightmap.npy"), assemble_lightmap(size, records, "value"))
        if settings.noise is None:
            _save_npy(os.path.join(out_dir, "lightmap_exact.npy"),
                      assemble_lightmap(size, records, "exact_value"))
    seconds = time.perf_counter() - start
    write_json_atomic(os.path.join(out_dir, "summary.json"), {
        "files": len(records), "simulations": len(jobs), "resumed": len(entries) - len(todo),
        "seconds": seconds, "oracle_calls": int(sum(r["oracle_calls"] for r in records)),
        **settings.to_dict()})
    return RunSummary(out_dir, records, seconds, len(jobs), len(entries) - len(todo))


def _save_npy(path, array) -> None:
    tmp = path + ".tmp.npy"
    np.save(tmp, array)
    os.replace(tmp, path)
