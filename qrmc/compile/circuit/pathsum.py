"""P: each term of the path sum as one multi-controlled X on the objective qubit."""

from __future__ import annotations

from qiskit import QuantumCircuit
from qiskit.circuit.library import XGate

from .ir import PathTerm

__all__ = ["lower_path_term", "controlled_x"]


def controlled_x(qc: QuantumCircuit, target: int, literals) -> None:
    """X on target when every (qubit, bit) literal holds; open controls for bit 0."""
    if not literals:
        qc.x(target)
        return
    qubits = [q for q, _ in literals]
    state = "".join(str(b) for _, b in reversed(literals))  # Qiskit: rightmost char = first control
    if len(literals) == 1 and state == "1":
        qc.cx(qubits[0], target)
        return
    qc.append(XGate().control(len(literals), ctrl_state=state), qubits + [target])


def lower_path_term(qc: QuantumCircuit, op: PathTerm) -> None:
    controlled_x(qc, op.target, op.controls)
