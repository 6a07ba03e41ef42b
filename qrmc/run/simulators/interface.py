"""The one interface every simulator backend implements."""

from __future__ import annotations

from qiskit import QuantumCircuit

__all__ = ["Simulator"]


class Simulator:
    """prepare(): the circuit in the gates this backend runs; prepare_repeated(): the same for a circuit
    that will run many times in a row (the Grover operator), which a backend may make cheaper to run;
    probability(): exact Pr(objective = 1); run(): measured ones in `shots` runs, optionally from a
    kept state and returning the final one."""

    name = "abstract"
    noise_model = None

    def prepare(self, qc: QuantumCircuit) -> QuantumCircuit:  # pragma: no cover
        raise NotImplementedError

    def prepare_repeated(self, qc: QuantumCircuit) -> QuantumCircuit:
        return self.prepare(qc)

    def probability(self, qc: QuantumCircuit, objective: int) -> float:  # pragma: no cover
        raise NotImplementedError

    def run(self, qc: QuantumCircuit, objective: int, shots: int, seed: int, *, initial=None,
            keep_state: bool = False):  # pragma: no cover
        raise NotImplementedError
