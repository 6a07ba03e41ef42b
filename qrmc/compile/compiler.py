"""The straight-line driver: scene file -> walk -> oracles -> passes -> QASM files, manifest, stats."""

from __future__ import annotations

import os
import time
from dataclasses import dataclass

from qrmc.compile.circuit.lower import lower
from qrmc.compile.emission import file_entry, file_header, manifest_document
from qrmc.compile.circuit.assemble import assemble
from qrmc.compile.camera_output import CameraPlan
from qrmc.qasm import emit_qasm, for_profile
from qrmc.qasm.profiles import PROFILES
from qrmc.qasm.targets import TARGETS
from qrmc.errors import InputError
from qrmc.files.atomic import sha256_file, sha256_text, staged_directory, write_json_atomic, write_text_atomic
from qrmc.files.manifest import CHANNELS, MANIFEST_NAME, STATS_NAME
from .passes import PASSES, PassManager
from qrmc.compile.scene.loader import load_scene
from qrmc.qasm.gate_counts import file_stats, summarize
from .validate import check_walks
from qrmc.compile.walk.walk_model import WalkModel, build_walk

__all__ = ["compile_scene", "CompileResult", "default_out_dir", "qasm_file_name"]


@dataclass(frozen=True)
class CompileResult:
    out_dir: str
    manifest: dict
    stats: dict
    seconds: float
    notes: tuple = ()  # messages for the user (e.g. the camera evaluation chosen)


def default_out_dir(scene_name: str) -> str:
    return os.path.join("qasm_out", scene_name)


def qasm_file_name(pixel, channel: int) -> str:
    return f"px_{pixel.label}_{CHANNELS[channel]}.qasm"


def compile_scene(scene_path, out_dir=None, *, profile: str = "portable", target: str = "openqasm",
                  passes=PASSES, progress=None, evaluation=None, paths=None) -> CompileResult:
    """Compile every pixel and channel.  Nothing is written unless the whole compile succeeds."""
    if profile not in PROFILES:
        raise InputError(f"unknown profile '{profile}'; expected one of {', '.join(PROFILES)}", field="--profile")
    if target not in TARGETS:
        raise InputError(f"unknown target '{target}'; expected one of {', '.join(TARGETS)}", field="--target")
    if target == "braket" and profile != "portable":
        raise InputError("the braket target needs the portable profile (Braket's simulator mis-applies "
                         "ctrl @ on non-adjacent qubits)", field="--profile")
    manager = PassManager(passes)
    start = time.perf_counter()
    scene = load_scene(scene_path)
    model = build_walk(scene)
    check_walks(model)
    cam = CameraPlan(model, manager, evaluation, paths) if model.camera is not None else None  # camera_output.py
    out_dir = out_dir or default_out_dir(scene.name)
    scene_sha = sha256_file(scene.source)
    jobs = cam.jobs() if cam else [(p, c) for p in model.pixels for c in range(len(CHANNELS))]
    if progress is not None:
        progress.start(len(jobs))
    entries, per_file = [], {}
    with staged_directory(out_dir) as stage:
        for pixel, channel in jobs:
            oracle = cam.oracle(pixel, channel) if cam else manager.run(assemble(model, pixel, channel))
            qc = lower(oracle)
            emitted = for_profile(qc, profile)
            header = file_header(model, oracle, pixel, channel, profile, target, scene_sha,
                                 value=cam.value_terms(pixel, channel) if cam else None)
            if cam:
                header += "\n" + "\n".join(cam.header_lines(pixel, channel))
            text = emit_qasm(emitted, header=header, target=target, measure=oracle.objective)
            name = qasm_file_name(pixel, channel)
            write_text_atomic(os.path.join(stage, name), text)
            per_file[name] = file_stats(emitted, oracle.layout.to_dict(),
                                        decomposed=emitted if profile == "portable" else None)
            entries.append(file_entry(name, model, oracle, pixel, channel, sha256_text(text)))
            if cam:
                entries[-1].update(cam.entry_fields(pixel, channel))
            if progress is not None:
                progress.advance()
        seconds = time.perf_counter() - start
        manifest = manifest_document(model, entries, profile=profile, target=target,
                                     scene_sha=scene_sha, passes=cam.passes(manager.names) if cam else manager.names)
        if cam:
            manifest["camera"] = cam.section(entries)
        stats = {"scene": scene.name, "profile": profile, "target": target,
                 "compile_seconds": seconds, "summary": summarize(per_file), "files": per_file}
        write_json_atomic(os.path.join(stage, STATS_NAME), stats)
        write_json_atomic(os.path.join(stage, MANIFEST_NAME), manifest)  # last: marks completeness
    return CompileResult(out_dir=out_dir, manifest=manifest, stats=stats, seconds=seconds,
                         notes=(cam.note,) if cam else ())
