"""Reading the compiler's output back as files: the manifest plus each QASM oracle, nothing else."""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass

from qrmc.errors import InputError
from qrmc.files.manifest import read_manifest
from qrmc.qasm.reader import load_qasm_circuit

__all__ = ["OracleEntry", "read_oracles", "content_key", "load_oracle"]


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
    value_offset: float = 0.0  # camera hits: value = value_offset + value_scale * Pr (Le(x0), classical)


def content_key(text: str) -> str:
    body = "\n".join(line for line in text.splitlines() if not line.lstrip().startswith("//"))
    return hashlib.sha256(body.encode()).hexdigest()


def read_oracles(folder) -> tuple[dict, list[OracleEntry]]:
    manifest = read_manifest(folder)
    target = manifest.get("target", "openqasm")
    entries = []
    for i, e in enumerate(manifest["files"]):
        path = os.path.join(os.fspath(folder), e["file"])
        try:
            with open(path, encoding="utf-8") as fh:
                text = fh.read()
        except FileNotFoundError:
            raise InputError("listed in the manifest but missing", file=path) from None
        except (OSError, UnicodeDecodeError) as exc:
            raise InputError(f"cannot read QASM file: {exc}", file=path) from None
        entries.append(OracleEntry(i, e["file"], path, tuple(e["pixel"]), e["channel"], e["objective"],
                                   e["num_qubits"], float(e["value_scale"]), target, content_key(text),
                                   float(e.get("value_offset", 0.0))))
    return manifest, entries


def load_oracle(entry: OracleEntry):
    """The oracle A as a Qiskit circuit, final measurements removed; checks it fits the manifest."""
    qc = load_qasm_circuit(entry.path, entry.target)
    qc.remove_final_measurements()
    if qc.num_qubits != entry.num_qubits:
        raise InputError(f"has {qc.num_qubits} qubits but the manifest says {entry.num_qubits}",
                         file=entry.path)
    if not 0 <= entry.objective < qc.num_qubits:
        raise InputError(f"objective qubit {entry.objective} is out of range for {qc.num_qubits} qubits",
                         file=entry.path)
    return qc
