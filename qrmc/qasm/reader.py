"""Reading OpenQASM 3 files back: the openqasm3 reference grammar and AST builder, then
qiskit-qasm3-import's converter.

ANTLR's full LL prediction costs seconds per oracle in Python; like ANTLR's own two-stage recipe we
first try SLL prediction with a bail-out strategy, which yields the same tree when it succeeds, and
fall back to openqasm3.parse (full LL, exact error messages) when it does not.
"""

from __future__ import annotations

import re

from .targets import GATE_NAMES
from qrmc.errors import InputError

__all__ = ["parse_program", "braket_to_openqasm", "load_qasm_circuit", "qasm_text_to_circuit"]

_BRAKET_TO_QASM = {braket: qasm for qasm, braket in
                   (pair for pair in GATE_NAMES.values() if pair[1] is not None) if braket != qasm}


def parse_program(text: str):
    import openqasm3
    from antlr4 import CommonTokenStream, InputStream
    from antlr4.atn.PredictionMode import PredictionMode
    from antlr4.error.ErrorStrategy import BailErrorStrategy
    from antlr4.error.Errors import ParseCancellationException, RecognitionException
    from openqasm3._antlr.qasm3Lexer import qasm3Lexer
    from openqasm3._antlr.qasm3Parser import qasm3Parser
    from openqasm3.parser import QASMNodeVisitor

    try:
        lexer = qasm3Lexer(InputStream(text))
        lexer.removeErrorListeners()
        parser = qasm3Parser(CommonTokenStream(lexer))
        parser.removeErrorListeners()
        parser._interp.predictionMode = PredictionMode.SLL
        parser._errHandler = BailErrorStrategy()
        tree = parser.program()
        if lexer._hitEOF and parser.getNumberOfSyntaxErrors() == 0:
            return QASMNodeVisitor().visitProgram(tree)
    except (ParseCancellationException, RecognitionException):
        pass
    except Exception:  # the visitor rejects some constructs; the full parser gives the message
        pass
    return openqasm3.parse(text)


def braket_to_openqasm(text: str) -> str:
    """Rename Braket's built-in gates to stdgates.inc names so Qiskit's importer can read the file."""
    first, rest = text.split("\n", 1)
    pattern = re.compile(r"^(\s*)(" + "|".join(map(re.escape, _BRAKET_TO_QASM)) + r")\b", re.M)
    rest = pattern.sub(lambda m: m.group(1) + _BRAKET_TO_QASM[m.group(2)], rest)
    return f'{first}\ninclude "stdgates.inc";\n{rest}'


def qasm_text_to_circuit(text: str, target: str = "openqasm", *, file: str | None = None):
    import qiskit_qasm3_import

    if target == "braket":
        text = braket_to_openqasm(text)
    try:
        return qiskit_qasm3_import.convert(parse_program(text))
    except Exception as exc:  # the parser and importer raise several unrelated types
        raise InputError(f"not valid OpenQASM 3 for qiskit-qasm3-import: {exc}", file=file) from None


def load_qasm_circuit(path, target: str = "openqasm"):
    """Parse one OpenQASM 3 file; InputError naming the file if it cannot be read or parsed."""
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read QASM file: {exc}", file=str(path)) from None
    return qasm_text_to_circuit(text, target, file=str(path))
