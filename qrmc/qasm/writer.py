"""Writer: a Qiskit circuit -> OpenQASM text for a target (OpenQASM 3 through the openqasm3 AST and
printer; OpenQASM 2 line by line, its grammar being a small subset).

Angles are float literals printed with repr, which round-trips every float64 exactly.  A circuit with
no gates gets one identity u3(0, 0, 0) on the measured qubit: some consumers (Braket's Circuit path) refuse a
program without a gate.
"""

from __future__ import annotations

import math

from openqasm3 import ast, dumps
from qiskit import QuantumCircuit
from qiskit.circuit import ControlledGate

from .targets import TARGETS, gate_name, needs_portable

__all__ = ["build_program", "emit_qasm", "qasm2_float"]

REGISTER = "q"


def _check_angle(value) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"non-finite gate angle {value!r}")
    return value


def _float(value: float) -> ast.Expression:
    value = _check_angle(value)
    if value < 0 or (value == 0 and math.copysign(1.0, value) < 0):
        return ast.UnaryExpression(ast.UnaryOperator["-"], ast.FloatLiteral(-value))
    return ast.FloatLiteral(value)


def qasm2_float(value: float) -> str:
    """repr, with the decimal point OpenQASM 2's real literal requires (1e-05 -> 1.0e-05)."""
    text = repr(_check_angle(value))
    mantissa, e, exponent = text.partition("e")
    if "." not in mantissa:
        mantissa += ".0"
    return mantissa + e + exponent


def _qubit(index: int) -> ast.IndexedIdentifier:
    return ast.IndexedIdentifier(ast.Identifier(REGISTER), [[ast.IntegerLiteral(index)]])


def _instructions(qc: QuantumCircuit, target: str, measure: int | None):
    """(name, control count, params, qubit indices) per gate; an identity if there is none."""
    out = []
    for inst in qc.data:
        op = inst.operation
        if op.name == "barrier":
            continue
        qubits = [qc.find_bit(q).index for q in inst.qubits]
        name, controls, params = gate_name(op.name, target), 0, op.params
        if name is None and isinstance(op, ControlledGate):
            if needs_portable(target):
                raise ValueError(f"gate {op.name!r} has no {target} form; use the portable profile")
            if op.ctrl_state != (1 << op.num_ctrl_qubits) - 1:
                raise ValueError(f"gate {op.name!r} has open controls; the compact profile closes them")
            name, controls, params = gate_name(op.base_gate.name, target), op.num_ctrl_qubits, op.base_gate.params
        if name is None:
            raise ValueError(f"gate {op.name!r} is outside the emitter's {target} vocabulary")
        out.append((name, controls, [_check_angle(p) for p in params], qubits))
    if not out:  # u3(0, 0, 0): every reader knows it (Braket's `i` is unknown to pyqasm)
        out.append((gate_name("u", target), 0, [0.0, 0.0, 0.0], [measure if measure is not None else 0]))
    return out


def build_program(qc: QuantumCircuit, *, target: str = "openqasm", measure: int | None = None) -> ast.Program:
    """The OpenQASM 3 program (targets openqasm and braket)."""
    qc = qc.remove_final_measurements(inplace=False) if qc.num_clbits else qc
    statements: list[ast.Statement] = []
    if target != "braket":
        statements.append(ast.Include("stdgates.inc"))
    statements.append(ast.QubitDeclaration(ast.Identifier(REGISTER), ast.IntegerLiteral(qc.num_qubits)))
    if measure is not None:
        statements.append(ast.ClassicalDeclaration(ast.BitType(ast.IntegerLiteral(1)), ast.Identifier("c"), None))
    for name, controls, params, qubits in _instructions(qc, target, measure):
        mods = [ast.QuantumGateModifier(ast.GateModifierName.ctrl,
                                        ast.IntegerLiteral(controls) if controls > 1 else None)] if controls else []
        statements.append(ast.QuantumGate(modifiers=mods, name=ast.Identifier(name),
                                          arguments=[_float(p) for p in params],
                                          qubits=[_qubit(i) for i in qubits]))
    if measure is not None:
        statements.append(ast.QuantumMeasurementStatement(
            ast.QuantumMeasurement(_qubit(measure)),
            ast.IndexedIdentifier(ast.Identifier("c"), [[ast.IntegerLiteral(0)]])))
    return ast.Program(statements=statements, version="3.0")


def _qasm2_text(qc: QuantumCircuit, measure: int | None, comment: str) -> str:
    qc = qc.remove_final_measurements(inplace=False) if qc.num_clbits else qc
    lines = ["OPENQASM 2.0;", comment.rstrip("\n"), 'include "qelib1.inc";', f"qreg {REGISTER}[{qc.num_qubits}];"]
    if measure is not None:
        lines.append("creg c[1];")
    for name, _, params, qubits in _instructions(qc, "qasm2", measure):
        args = f"({', '.join(qasm2_float(p) for p in params)})" if params else ""
        lines.append(f"{name}{args} {', '.join(f'{REGISTER}[{i}]' for i in qubits)};")
    if measure is not None:
        lines.append(f"measure {REGISTER}[{measure}] -> c[0];")
    return "\n".join(line for line in lines if line) + "\n"


def emit_qasm(qc: QuantumCircuit, *, header: str = "", target: str = "openqasm",
              measure: int | None = None) -> str:
    if target not in TARGETS:
        raise ValueError(f"unknown target {target!r}; expected one of {TARGETS}")
    comment = "".join(f"// {line}\n" if line else "//\n" for line in header.splitlines())
    if target == "qasm2":
        return _qasm2_text(qc, measure, comment)
    text = dumps(build_program(qc, target=target, measure=measure))
    # the version line must stay first for some consumers; comments follow it
    first, rest = text.split("\n", 1)
    return f"{first}\n{comment}{rest}"
