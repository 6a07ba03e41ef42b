"""The manifest: the one file the runner reads to know what each QASM file is (docs/circuits.md)."""

from __future__ import annotations

import os

from qrmc.errors import InputError
from .jsondoc import read_json_document

__all__ = ["MANIFEST_NAME", "STATS_NAME", "FORMAT", "CHANNELS", "read_manifest"]

MANIFEST_NAME = "manifest.json"
STATS_NAME = "stats.json"
FORMAT = "qrmc-manifest/1"
CHANNELS = ("r", "g", "b")  # colour channels, in manifest and light-map order


_ENTRY_KEYS = {"file": str, "pixel": list, "channel": str, "objective": int, "num_qubits": int,
               "value_scale": (int, float)}


def read_manifest(folder) -> dict:
    """Load and check a manifest; every problem is an InputError naming the file and field."""
    path = os.path.join(os.fspath(folder), MANIFEST_NAME)
    doc = read_json_document(path, "manifest", FORMAT,
                             missing="no manifest here; expected the output folder of `qrmc compile`")
    files = doc.get("files")
    if not isinstance(files, list):
        raise InputError("expected a list of files", file=path, field="files")
    for i, entry in enumerate(files):
        if not isinstance(entry, dict):
            raise InputError("expected a mapping", file=path, field=f"files[{i}]")
        for key, kind in _ENTRY_KEYS.items():
            if not isinstance(entry.get(key), kind) or isinstance(entry.get(key), bool):
                raise InputError(f"missing or wrong type (expected {getattr(kind, '__name__', 'number')})",
                                 file=path, field=f"files[{i}].{key}")
        if not 0 <= entry["objective"] < entry["num_qubits"]:
            raise InputError(f"objective qubit {entry['objective']} is out of range for "
                             f"{entry['num_qubits']} qubits", file=path, field=f"files[{i}].objective")
        if os.path.isabs(entry["file"]) or ".." in entry["file"].split("/"):
            raise InputError("file names must be relative to the manifest's folder", file=path,
                             field=f"files[{i}].file")
    return doc
