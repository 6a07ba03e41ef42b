"""Reading the compiler's output back as files: the manifest plus each QASM oracle, nothing else."""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass

from qrmc.errors import InputError
from qrmc.files.jsondoc import read_regular_bytes
from qrmc.files.manifest import MANIFEST_NAME, read_manifest, resolve_inside
from qrmc.qasm import PROFILES, TARGETS
from qrmc.qasm.final_measure import without_final_measurements
from qrmc.qasm.reader import qasm_text_to_circuit

__all__ = ["OracleEntry", "read_oracles", "content_key", "load_oracle", "MAX_QASM_BYTES"]

MAX_QASM_BYTES = 1 << 30  # far above any oracle qrmc writes; keeps /dev/zero-like files out


@dataclass(frozen=True)
class OracleEntry:
    index: int  # position in the manifest: the pixel's random stream is keyed by it
    file: str
    path: str
    pixel: tuple[int, ...]
    channel: str
    objective: int
    num_qubits: int
    value_scale: float
    target: str
    key: str  # hash of the file without comment lines: equal keys, equal oracles
    sha256: str = ""  # hash of the file as read now
    manifest_sha256: str = ""  # hash the manifest records
    edited: bool = False  # sha256 != manifest_sha256, accepted with accept_edited
    value_offset: float = 0.0  # camera hits: value = value_offset + value_scale * Pr (Le(x0), classical)


def content_key(text: str) -> str:
    body = "\n".join(line for line in text.splitlines() if not line.lstrip().startswith("//"))
    return hashlib.sha256(body.encode()).hexdigest()


def read_oracles(folder, *, accept_edited: bool = False) -> tuple[dict, list[OracleEntry]]:
    """The checked manifest and one entry per file, each file checked against its manifest hash.

    A file whose hash differs is an InputError naming it, unless accept_edited: then it is
    re-hashed and marked `edited`.
    """
    manifest = read_manifest(folder, targets=TARGETS, profiles=PROFILES)
    man_path = os.path.join(os.fspath(folder), MANIFEST_NAME)
    target = manifest.get("target", "openqasm")
    entries = []
    for i, e in enumerate(manifest["files"]):
        path = resolve_inside(folder, e["file"], man_path, f"files[{i}].file")
        data = read_regular_bytes(path, "QASM file", max_bytes=MAX_QASM_BYTES,
                                  missing=f"listed in {man_path} as files[{i}].file but missing")
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise InputError(f"cannot read QASM file: not UTF-8 ({exc.reason} at byte {exc.start})",
                             file=path) from None
        sha = hashlib.sha256(data).hexdigest()
        edited = sha != e["sha256"]
        if edited and not accept_edited:
            raise InputError(f"changed since it was compiled (sha256 {sha[:12]}..., the manifest says "
                             f"{e['sha256'][:12]}...); recompile, or pass --accept-edited to run it as it is "
                             "now", file=path)
        entries.append(OracleEntry(i, e["file"], path, tuple(e["pixel"]), e["channel"], e["objective"],
                                   e["num_qubits"], float(e["value_scale"]), target, content_key(text),
                                   sha, e["sha256"], edited, float(e.get("value_offset", 0.0))))
    return manifest, entries


def load_oracle(entry: OracleEntry):
    """The oracle A as a Qiskit circuit, final measurements removed; checks it fits the manifest and
    that the file is still the one hashed when the run began (a worker may read it minutes later)."""
    try:
        with open(entry.path, "rb") as fh:
            data = fh.read()
        text = data.decode("utf-8").replace("\r\n", "\n").replace("\r", "\n")  # as text mode reads it
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read QASM file: {exc}", file=entry.path) from None
    if entry.sha256 and hashlib.sha256(data).hexdigest() != entry.sha256:
        raise InputError("changed while this run was reading it (its sha256 differs from the one taken at "
                         "the start of the run); run again", file=entry.path)
    qc = without_final_measurements(qasm_text_to_circuit(text, entry.target, file=entry.path))
    if qc.num_qubits != entry.num_qubits:
        raise InputError(f"has {qc.num_qubits} qubits but the manifest says {entry.num_qubits}",
                         file=entry.path)
    if not 0 <= entry.objective < qc.num_qubits:
        raise InputError(f"objective qubit {entry.objective} is out of range for {qc.num_qubits} qubits",
                         file=entry.path)
    return qc
