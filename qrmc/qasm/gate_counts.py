"""Statistics of emitted oracles: qubits per register, depth, gate counts, as emitted and in {cx, u}."""

from __future__ import annotations

from qiskit import QuantumCircuit

from .profiles import decompose_cx_u

__all__ = ["circuit_stats", "file_stats", "summarize"]


def circuit_stats(qc: QuantumCircuit) -> dict:
    ops = {k: int(v) for k, v in sorted(qc.count_ops().items())}
    return {"depth": int(qc.depth()), "size": int(sum(ops.values())), "ops": ops}


def file_stats(emitted: QuantumCircuit, registers: dict, *, decomposed: QuantumCircuit | None = None) -> dict:
    """`decomposed` may be passed when the emitted circuit already is the {cx, u} decomposition."""
    dec = decomposed if decomposed is not None else decompose_cx_u(emitted)
    d = circuit_stats(dec)
    e = d if dec is emitted else circuit_stats(emitted)  # depth is costly: once for one circuit
    return {
        "qubits": emitted.num_qubits,
        "registers": {name: len(qs) for name, qs in registers.items()},
        "emitted": e,
        "cx_u": {"depth": d["depth"], "size": d["size"], "cx": d["ops"].get("cx", 0),
                 "u": d["ops"].get("u", 0)},
    }


def summarize(per_file: dict[str, dict]) -> dict:
    if not per_file:
        return {"files": 0}
    largest = max(per_file, key=lambda k: (per_file[k]["cx_u"]["cx"], per_file[k]["qubits"]))
    widest = max(per_file, key=lambda k: per_file[k]["qubits"])
    deepest = max(per_file, key=lambda k: per_file[k]["cx_u"]["depth"])
    return {
        "files": len(per_file),
        "total_cx": sum(s["cx_u"]["cx"] for s in per_file.values()),
        "total_u": sum(s["cx_u"]["u"] for s in per_file.values()),
        "total_emitted_ops": sum(s["emitted"]["size"] for s in per_file.values()),
        "max_qubits": per_file[widest]["qubits"],
        "max_cx_u_depth": per_file[deepest]["cx_u"]["depth"],
        "largest": {"file": largest, **per_file[largest]},
    }
