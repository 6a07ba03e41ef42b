"""Read emitted files back: stats from stats.json when hashes match, else from the QASM itself."""

from __future__ import annotations

import json
import os

from qrmc.files.atomic import sha256_file
from qrmc.files.manifest import STATS_NAME, read_manifest
from qrmc.qasm.reader import load_qasm_circuit
from qrmc.qasm.gate_counts import file_stats, summarize

__all__ = ["folder_stats"]


def folder_stats(folder) -> dict:
    manifest = read_manifest(folder)
    cached = os.path.join(folder, STATS_NAME)
    if os.path.exists(cached):
        with open(cached, encoding="utf-8") as fh:
            try:
                stats = json.load(fh)
            except json.JSONDecodeError:
                stats = None
        if stats and all(os.path.exists(os.path.join(folder, e["file"]))
                         and sha256_file(os.path.join(folder, e["file"])) == e.get("sha256")
                         for e in manifest["files"]):
            return stats
    per_file = {}
    for entry in manifest["files"]:
        qc = load_qasm_circuit(os.path.join(folder, entry["file"]), manifest.get("target", "openqasm"))
        qc.remove_final_measurements()
        per_file[entry["file"]] = file_stats(qc, entry.get("registers", {}))
    return {"scene": manifest["scene"]["name"], "profile": manifest.get("profile"),
            "target": manifest.get("target"), "summary": summarize(per_file), "files": per_file,
            "recomputed": True}
