"""Lower the oracle IR to a Qiskit circuit, one family module per op type."""

from __future__ import annotations

from qiskit import QuantumCircuit

from .scatter import lower_coin
from .prepare import lower_prepare_basis, lower_prepare_state, lower_prepare_uniform
from .ir import Coin, Oracle, PathTerm, PrepareBasis, PrepareState, PrepareUniform, Sample, Shift, TraceShift
from .pathsum import lower_path_term
from .encode import lower_sample
from .shift import lower_shift
from .trace_shift import lower_trace_shift
from .history import ControlledPrepare, lower_controlled_prepare
from .szegedy import Copy, ReflectZero, SwapRegisters, lower_copy, lower_reflect_zero, lower_swap

__all__ = ["lower", "lower_op"]

_LOWER = {
    PrepareBasis: lower_prepare_basis,
    PrepareUniform: lower_prepare_uniform,
    PrepareState: lower_prepare_state,
    Coin: lower_coin,
    Shift: lower_shift,
    TraceShift: lower_trace_shift,
    Sample: lower_sample,
    PathTerm: lower_path_term,
    ControlledPrepare: lower_controlled_prepare,
    Copy: lower_copy,
    ReflectZero: lower_reflect_zero,
    SwapRegisters: lower_swap,
}


def lower_op(qc: QuantumCircuit, op) -> None:
    _LOWER[type(op)](qc, op)


def lower(oracle: Oracle) -> QuantumCircuit:
    qc = QuantumCircuit(oracle.layout.num_qubits, name="oracle")
    for op in oracle.ops:
        lower_op(qc, op)
    return qc
