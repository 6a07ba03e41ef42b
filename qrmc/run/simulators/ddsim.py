"""MQT DDSim's decision-diagram backend: the state is stored as a DD, whose size follows the walk's
sparse support rather than 2^n, so registers too wide for a statevector still run."""

from __future__ import annotations

import numpy as np
from qiskit import QuantumCircuit

from .aer import aer_ready
from .interface import Simulator

__all__ = ["DDSimBackend", "DDState", "ddsim_available"]

_Z = np.array([[1, 0], [0, -1]], dtype=complex)


def ddsim_available() -> bool:
    try:
        import mqt.core.dd  # noqa: F401
        from mqt.core.plugins.qiskit import qiskit_to_mqt  # noqa: F401
    except ImportError:
        return False
    return True


class DDState:
    """A final state kept for a later Q^(k - k') continuation: the DD and the package that owns it."""

    __slots__ = ("package", "vector", "num_qubits")

    def __init__(self, package, vector, num_qubits: int):
        self.package, self.vector, self.num_qubits = package, vector, num_qubits


class DDSimBackend(Simulator):
    """Exact Pr(objective = 1) as (1 - <Z_objective>)/2 on the final DD (no shots, no 2^n vector);
    circuit mode draws Binomial(shots, Pr) from the simulated Q^k A state with the given seed, which is
    the law of `shots` measurements of that state.  No noise models (exit 2 before any work)."""

    name = "ddsim"

    def __init__(self):
        if not ddsim_available():
            raise ImportError("mqt.ddsim is not installed (pip install 'qrmc[ddsim]')")
        self.names = None

    def prepare(self, qc: QuantumCircuit) -> QuantumCircuit:
        # open controls become X-conjugated mcx/mcphase, which mqt imports natively
        return aer_ready(qc)

    def _simulate(self, qc: QuantumCircuit, initial: DDState | None) -> DDState:
        import mqt.core.dd as dd
        from mqt.core.plugins.qiskit import qiskit_to_mqt
        comp = qiskit_to_mqt(qc)
        n = qc.num_qubits
        if initial is None:
            package = dd.DDPackage(n)
            start = package.zero_state(n)  # returned with its reference count raised
        else:
            package, start = initial.package, initial.vector
            package.inc_ref_vec(start)  # simulate() releases its input; the kept state must survive
        return DDState(package, dd.simulate(comp, start, package), n)

    @staticmethod
    def _ones_probability(state: DDState, objective: int) -> float:
        z = state.package.single_qubit_gate(_Z, objective)
        p = 0.5 * (1.0 - float(state.package.expectation_value(z, state.vector)))
        return float(min(1.0, max(0.0, p)))

    def probability(self, qc: QuantumCircuit, objective: int) -> float:
        return self._ones_probability(self._simulate(qc, None), objective)

    def run(self, qc: QuantumCircuit, objective: int, shots: int, seed: int, *, initial=None,
            keep_state: bool = False):
        state = self._simulate(qc, initial)
        p = self._ones_probability(state, objective)
        ones = int(np.random.default_rng(seed).binomial(shots, p))
        return ones, (state if keep_state else None)
