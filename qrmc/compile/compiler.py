"""The straight-line driver: scene file -> walk -> oracles -> passes -> QASM files, manifest, stats."""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, replace

from qrmc.compile.circuit.lower import lower
from qrmc.compile.emission import file_entry, file_header, manifest_document
from qrmc.compile.circuit.walks import assemble_walk, require_walk_supported
from qrmc.compile.scene.description import WALKS
from qrmc.qasm import emit_qasm, for_profile
from qrmc.qasm.profiles import PROFILES
from qrmc.qasm.targets import TARGETS, needs_portable
from qrmc.errors import InputError
from qrmc.files.atomic import sha256_file, sha256_text, staged_directory, write_json_atomic, write_text_atomic
from qrmc.files.manifest import CHANNELS, MANIFEST_NAME, STATS_NAME
from qrmc.files.output_folder import COMPILE_OUTPUT
from .passes import PASSES, PassManager
from qrmc.compile.scene.loader import TRACE_WALK, load_scene, with_shift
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
    cleaned: tuple[str, ...] = ()  # stale staging folders of interrupted compiles, deleted first


def default_out_dir(scene_name: str) -> str:
    return os.path.join("qasm_out", scene_name)


def qasm_file_name(pixel, channel: int) -> str:
    return f"px_{pixel.label}_{CHANNELS[channel]}.qasm"


def compile_scene(scene_path, out_dir=None, *, profile: str = "portable", target: str = "openqasm",
                  passes=PASSES, shift: str | None = None, progress=None,
                  table_dirs=(), walk: str | None = None) -> CompileResult:
    """Compile every pixel and channel.  Nothing is written unless the whole compile succeeds, and
    `out_dir` is replaced only if it is missing, empty or an earlier compile's output (files/output_folder.py)."""
    if profile not in PROFILES:
        raise InputError(f"unknown profile '{profile}'; expected one of {', '.join(PROFILES)}", field="--profile")
    if target not in TARGETS:
        raise InputError(f"unknown target '{target}'; expected one of {', '.join(TARGETS)}", field="--target")
    if needs_portable(target) and profile != "portable":
        raise InputError(f"the {target} target needs the portable profile ({target} files take no gate "
                         "modifiers)", field="--profile")
    if walk is not None and walk not in WALKS:
        raise InputError(f"unknown walk '{walk}'; expected one of {', '.join(WALKS)}", field="--walk")
    manager = PassManager(passes)
    start = time.perf_counter()
    scene = with_shift(load_scene(scene_path, table_dirs=table_dirs), shift)
    if walk is not None:  # the command line overrides the scene's `walk:`
        scene = replace(scene, walk=walk)
    if scene.shift == "trace" and scene.walk != "coined":
        raise InputError(TRACE_WALK, file=scene.source, field="--walk")
    model = build_walk(scene)
    require_walk_supported(model)
    if model.walk == "szegedy":  # reachability does not model its reflections
        from qrmc.compile.circuit.assemble_szegedy import SZEGEDY_PASSES

        manager = PassManager(tuple(n for n in manager.names if n in SZEGEDY_PASSES))
    check_walks(model)
    out_dir = out_dir or default_out_dir(scene.name)
    scene_sha = sha256_file(scene.source)
    jobs = [(p, c) for p in model.pixels for c in range(len(CHANNELS))]
    if progress is not None:
        progress.start(len(jobs))
    entries, per_file = [], {}
    cleaned: list[str] = []
    with staged_directory(out_dir, rule=COMPILE_OUTPUT, protect=(scene.source,), cleaned=cleaned) as stage:
        for pixel, channel in jobs:
            oracle = manager.run(assemble_walk(model, pixel, channel))
            qc = lower(oracle)
            emitted = for_profile(qc, profile)
            text = emit_qasm(emitted, header=file_header(model, oracle, pixel, channel, profile, target,
                                                     scene_sha),
                             target=target, measure=oracle.objective)
            name = qasm_file_name(pixel, channel)
            write_text_atomic(os.path.join(stage, name), text)
            per_file[name] = file_stats(emitted, oracle.layout.to_dict(),
                                        decomposed=emitted if profile == "portable" else None)
            entries.append(file_entry(name, model, oracle, pixel, channel, sha256_text(text)))
            if progress is not None:
                progress.advance()
        seconds = time.perf_counter() - start
        manifest = manifest_document(model, entries, profile=profile, target=target,
                                     scene_sha=scene_sha, passes=manager.names)
        stats = {"scene": scene.name, "profile": profile, "target": target,
                 "compile_seconds": seconds, "summary": summarize(per_file), "files": per_file}
        write_json_atomic(os.path.join(stage, STATS_NAME), stats)
        write_json_atomic(os.path.join(stage, MANIFEST_NAME), manifest)  # last: marks completeness
    return CompileResult(out_dir=out_dir, manifest=manifest, stats=stats, seconds=seconds, cleaned=tuple(cleaned))
