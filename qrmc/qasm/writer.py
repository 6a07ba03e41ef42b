"""Builder: a Qiskit circuit -> openqasm3 AST; the openqasm3 printer writes the text.

Angles are float literals printed with repr, which round-trips every float64 exactly.
"""

from __future__ import annotations

import math

from openqasm3 import ast, dumps
from qiskit import QuantumCircuit
from qiskit.circuit import ControlledGate

from .targets import GATE_NAMES

__all__ = ["build_program", "emit_qasm"]

REGISTER = "q"


def _float(value: float) -> ast.Expression:
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"non-finite gate angle {value!r}")
    if value < 0 or (value == 0 and math.copysign(1.0, value) < 0):
        return ast.UnaryExpression(ast.UnaryOperator["-"], ast.FloatLiteral(-value))
    return ast.FloatLiteral(value)


def _qubit(index: int) -> ast.IndexedIdentifier:
    return ast.IndexedIdentifier(ast.Identifier(REGISTER), [[ast.IntegerLiteral(index)]])


def _gate_name(name: str, target: str) -> str | None:
    pair = GATE_NAMES.get(name)
    if pair is None:
        return None
    return pair[1] if target == "braket" else pair[0]


def _modifiers(gate: ControlledGate) -> list[ast.QuantumGateModifier]:
    mods = []
    bits = [(gate.ctrl_state >> i) & 1 for i in range(gate.num_ctrl_qubits)]
    i = 0
    while i < len(bits):
        j = i
        while j < len(bits) and bits[j] == bits[i]:
            j += 1
        kind = ast.GateModifierName.ctrl if bits[i] else ast.GateModifierName.negctrl
        mods.append(ast.QuantumGateModifier(kind, ast.IntegerLiteral(j - i) if j - i > 1 else None))
        i = j
    return mods


def build_program(qc: QuantumCircuit, *, target: str = "openqasm", measure: int | None = None) -> ast.Program:
    qc = qc.remove_final_measurements(inplace=False) if qc.num_clbits else qc
    statements: list[ast.Statement] = []
    if target != "braket":
        statements.append(ast.Include("stdgates.inc"))
    statements.append(ast.QubitDeclaration(ast.Identifier(REGISTER), ast.IntegerLiteral(qc.num_qubits)))
    if measure is not None:
        statements.append(ast.ClassicalDeclaration(ast.BitType(ast.IntegerLiteral(1)), ast.Identifier("c"), None))
    for inst in qc.data:
        op = inst.operation
        qubits = [_qubit(qc.find_bit(q).index) for q in inst.qubits]
        if op.name == "barrier":
            continue
        name = _gate_name(op.name, target)
        mods: list[ast.QuantumGateModifier] = []
        if name is None and isinstance(op, ControlledGate):
            name = _gate_name(op.base_gate.name, target)
            params = op.base_gate.params
            if name is None or target == "braket":
                raise ValueError(f"gate {op.name!r} has no {target} form; use the portable profile")
            mods = _modifiers(op)
        else:
            params = op.params
        if name is None:
            raise ValueError(f"gate {op.name!r} is outside the emitter's vocabulary")
        statements.append(ast.QuantumGate(modifiers=mods, name=ast.Identifier(name),
                                          arguments=[_float(p) for p in params], qubits=qubits))
    if measure is not None:
        statements.append(ast.QuantumMeasurementStatement(
            ast.QuantumMeasurement(_qubit(measure)),
            ast.IndexedIdentifier(ast.Identifier("c"), [[ast.IntegerLiteral(0)]])))
    return ast.Program(statements=statements, version="3.0")


def emit_qasm(qc: QuantumCircuit, *, header: str = "", target: str = "openqasm",
              measure: int | None = None) -> str:
    text = dumps(build_program(qc, target=target, measure=measure))
    comment = "".join(f"// {line}\n" if line else "//\n" for line in header.splitlines())
    # the version line must stay first for some consumers; comments follow it
    first, rest = text.split("\n", 1)
    return f"{first}\n{comment}{rest}"
