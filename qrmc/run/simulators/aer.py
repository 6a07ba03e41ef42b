"""Qiskit Aer's statevector backend.  Aer keeps multi-controlled gates native (faster than
decomposing them); only instructions Aer lacks are rewritten or decomposed."""

from __future__ import annotations

import math

import numpy as np
from qiskit import QuantumCircuit
from qiskit.circuit import ControlledGate
from qiskit.circuit.library import MCPhaseGate, MCXGate

from qrmc.errors import InputError

from .interface import Simulator

__all__ = ["AerSimulatorBackend", "aer_ready", "aer_devices", "FUSION_THRESHOLD", "PARALLEL_THRESHOLD"]

PARALLEL_THRESHOLD = 14  # qubits: below, OpenMP costs more than it saves (Aer's own default)
# Shot runs fuse gates at every width (Aer's default starts at 14 qubits): with prepare_repeated's
# blocks, a Grover iteration of a 12- or 13-qubit oracle runs in half the time (docs/benchmarks.md)
FUSION_THRESHOLD = 1


def aer_devices() -> tuple[str, ...]:
    """The devices this Aer build can use, e.g. ('CPU',) or ('CPU', 'GPU')."""
    from qiskit_aer import AerSimulator
    return tuple(AerSimulator().available_devices())


_NAMES: dict = {}


def _aer_names() -> set[str]:
    # building an AerSimulator to ask costs ~10 ms; the answer is the same for the whole process
    if "names" not in _NAMES:
        from qiskit_aer import AerSimulator
        _NAMES["names"] = frozenset(AerSimulator().configuration().basis_gates)
    return _NAMES["names"]


def aer_ready(qc: QuantumCircuit, names: set[str] | None = None) -> QuantumCircuit:
    """Rewrite open-controlled X/Z/P as X-conjugated mcx/mcphase; decompose anything else Aer lacks.

    A circuit that is already all native (every portable file: u3 and cx) is returned as it is."""
    names = names if names is not None else _aer_names()
    if all(name in names or name in ("measure", "barrier") for name in qc.count_ops()):
        return qc
    out = QuantumCircuit(*qc.qregs, *qc.cregs, global_phase=qc.global_phase)
    for inst in qc.data:
        op, qubits = inst.operation, list(inst.qubits)
        if op.name in names or op.name in ("measure", "barrier"):
            out.append(op, qubits, list(inst.clbits))
        elif isinstance(op, ControlledGate) and op.base_gate.name in ("x", "z", "p"):
            n = op.num_ctrl_qubits
            flips = [qubits[i] for i in range(n) if not (op.ctrl_state >> i) & 1]
            for q in flips:
                out.x(q)
            if op.base_gate.name == "x":
                out.append(MCXGate(n), qubits)
            else:
                phase = math.pi if op.base_gate.name == "z" else float(op.base_gate.params[0])
                out.append(MCPhaseGate(phase, n), qubits)
            for q in flips:
                out.x(q)
        elif op.definition is not None and op.name != "multiplexer":
            sub = aer_ready(op.definition, names)
            out.compose(sub, qubits=qubits, inplace=True)
        else:
            from qiskit import transpile
            from qiskit_aer import AerSimulator
            single = QuantumCircuit(len(qubits))
            single.append(op, range(len(qubits)))
            out.compose(transpile(single, AerSimulator(), optimization_level=0), qubits=qubits, inplace=True)
    return out


class AerSimulatorBackend(Simulator):
    """Qiskit Aer, statevector method; `threads` OpenMP threads per process (the runner gives each
    worker cores // workers), used only above Aer's statevector_parallel_threshold qubits."""

    name = "aer"

    def __init__(self, noise_model=None, threads: int = 1, device: str = "CPU"):
        from qiskit_aer import AerSimulator
        self.noise_model = noise_model
        self.threads = max(1, int(threads))
        self.device = device
        # one experiment at a time; shot-parallelism (noisy runs) within the same thread budget
        self.backend = AerSimulator(method="statevector", max_parallel_threads=self.threads,
                                    max_parallel_experiments=1, noise_model=noise_model, device=device,
                                    statevector_parallel_threshold=PARALLEL_THRESHOLD)
        # a noise model narrows the advertised basis to its own gates, but Aer still runs the rest
        # (noise applies only to the gates it names); keep the full native set
        self.names = _aer_names()

    def prepare(self, qc: QuantumCircuit) -> QuantumCircuit:
        return aer_ready(qc, self.names)

    def prepare_repeated(self, qc: QuantumCircuit) -> QuantumCircuit:
        """Noiseless: each run of two-qubit gates (with the one-qubit gates between) as one unitary,
        Qiskit's Collect2qBlocks and ConsolidateBlocks, so Aer reads tiny2d's 12-qubit Grover
        operator of 1,672 instructions as 617.  With a noise model the gates stay as written: the
        noise names them."""
        qc = aer_ready(qc, self.names)
        if self.noise_model is not None:
            return qc
        from qiskit.transpiler import PassManager
        from qiskit.transpiler.passes import Collect2qBlocks, ConsolidateBlocks
        return PassManager([Collect2qBlocks(), ConsolidateBlocks(force_consolidate=True)]).run(qc)

    def probability(self, qc: QuantumCircuit, objective: int) -> float:
        if self.noise_model is not None:
            raise InputError("exact probabilities ignore noise; use circuit mode with --noise")
        run = qc.copy()
        run.save_probabilities([objective])
        probs = np.asarray(self.backend.run(run).result().data()["probabilities"], float)
        return float(min(1.0, max(0.0, probs[1])))

    def run(self, qc: QuantumCircuit, objective: int, shots: int, seed: int, *, initial=None,
            keep_state: bool = False):
        """Ones measured on `objective` in `shots` runs of qc, started from |0...0> or from the
        statevector `initial`; with keep_state also the statevector before measurement."""
        from qiskit import ClassicalRegister
        run = QuantumCircuit(*qc.qregs, global_phase=qc.global_phase)
        if initial is not None:
            from qiskit_aer.library import SetStatevector
            run.append(SetStatevector(initial), run.qubits)
        run.compose(qc, inplace=True, copy=False)
        if keep_state:
            run.save_statevector()
        creg = ClassicalRegister(1, "m")
        run.add_register(creg)
        run.measure(run.qubits[objective], creg[0])
        fusion = {"fusion_threshold": FUSION_THRESHOLD} if self.noise_model is None else {}
        result = self.backend.run(run, shots=shots, seed_simulator=seed, **fusion).result()
        ones = int(result.get_counts().get("1", 0))
        if not keep_state:
            return ones, None
        state = np.asarray(result.data(0)["statevector"], dtype=complex)
        return ones, state / np.linalg.norm(state)  # rounding drift would fail Aer's norm check
