"""Gate families of the Szegedy walk (thesis eqs. 6.6-6.8): register copy, reflection about |0>, swap."""

from __future__ import annotations

from dataclasses import dataclass

from qiskit import QuantumCircuit

from .scatter import phase_flip

__all__ = ["Copy", "ReflectZero", "SwapRegisters", "lower_copy", "lower_reflect_zero", "lower_swap"]


@dataclass(frozen=True)
class Copy:
    """CX from each source qubit to its target: |a>|0> -> |a>|a>."""

    sources: tuple[int, ...]
    targets: tuple[int, ...]

    def operands(self) -> tuple[int, ...]:
        return self.sources + self.targets

    def remap(self, m: dict) -> Copy:
        return Copy(tuple(m[q] for q in self.sources), tuple(m[q] for q in self.targets))


@dataclass(frozen=True)
class ReflectZero:
    """2|0><0| - I on `qubits` up to a global -1: a phase flip of the all-zero state."""

    qubits: tuple[int, ...]

    def operands(self) -> tuple[int, ...]:
        return self.qubits

    def remap(self, m: dict) -> ReflectZero:
        return ReflectZero(tuple(m[q] for q in self.qubits))


@dataclass(frozen=True)
class SwapRegisters:
    """S of eq. 6.8: swap the current and the next (position, direction) registers, qubit by qubit."""

    step: int
    first: tuple[int, ...]
    second: tuple[int, ...]

    def operands(self) -> tuple[int, ...]:
        return self.first + self.second

    def remap(self, m: dict) -> SwapRegisters:
        return SwapRegisters(self.step, tuple(m[q] for q in self.first), tuple(m[q] for q in self.second))


def lower_copy(qc: QuantumCircuit, op: Copy) -> None:
    for a, b in zip(op.sources, op.targets):
        qc.cx(a, b)


def lower_reflect_zero(qc: QuantumCircuit, op: ReflectZero) -> None:
    phase_flip(qc, tuple((q, 0) for q in op.qubits))
    qc.global_phase += 3.141592653589793  # -(I - 2|0><0|) = 2|0><0| - I


def lower_swap(qc: QuantumCircuit, op: SwapRegisters) -> None:
    for a, b in zip(op.first, op.second):
        qc.swap(a, b)
