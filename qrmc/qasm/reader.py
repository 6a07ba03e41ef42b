"""Reading emitted OpenQASM back into Qiskit: the fastest reader that accepts the file, else the grammar.

1. Qiskit's Rust reader (`qiskit.qasm3.loads_experimental`): files without gate modifiers, i.e. the
   portable profile of both OpenQASM 3 targets (Braket names are renamed to stdgates first).  It
   refuses `ctrl(n) @ z` for n >= 3 (qiskit 2.6), so compact files go to the grammar directly.
2. The openqasm3 reference grammar and AST builder, then qiskit-qasm3-import's converter: compact
   files, and any file the Rust reader refuses, so that errors name the line.
   ANTLR's full LL prediction costs seconds per oracle in Python; like ANTLR's own two-stage recipe we
   first try SLL prediction with a bail-out strategy, which yields the same tree when it succeeds, and
   fall back to full LL for the exact error.  This uses openqasm3's generated lexer and parser
   (`openqasm3._antlr`), so openqasm3 is pinned in pyproject.toml and tests/test_reader.py checks it.
3. OpenQASM 2 (target qasm2): `qiskit.qasm2.loads` (Rust) with qelib1's gates as Qiskit's own.
Both OpenQASM 3 paths give the same circuit (gates, qubits, bit-identical angles): tests/test_reader.py.
"""

from __future__ import annotations

import os
import re
import tempfile
import warnings
from contextlib import contextmanager

from qrmc.errors import InputError

from .targets import GATE_NAMES

__all__ = ["parse_program", "braket_to_openqasm", "load_qasm_circuit", "qasm_text_to_circuit", "READERS"]

READERS = ("auto", "rust", "grammar")

_BRAKET_TO_QASM = {b: q for q, b in {pair[0]: pair[1] for pair in GATE_NAMES.values()
                                     if pair[1] is not None}.items() if b != q}
_LINE = re.compile(r"\b(?:line |L)?(\d+)[:,](\d+)")


class _Syntax(Exception):
    def __init__(self, line, column, message):
        super().__init__(message)
        self.line, self.column, self.message = line, column, message


def _listener():
    from antlr4.error.ErrorListener import ErrorListener

    class FirstError(ErrorListener):
        def syntaxError(self, recognizer, symbol, line, column, msg, e):
            raise _Syntax(line, column, msg)

    return FirstError()


def _parse_tree(text: str, sll: bool):
    from antlr4 import CommonTokenStream, InputStream
    from antlr4.atn.PredictionMode import PredictionMode
    from antlr4.error.ErrorStrategy import BailErrorStrategy
    from openqasm3._antlr.qasm3Lexer import qasm3Lexer
    from openqasm3._antlr.qasm3Parser import qasm3Parser

    lexer = qasm3Lexer(InputStream(text))
    lexer.removeErrorListeners()
    lexer.addErrorListener(_listener())
    parser = qasm3Parser(CommonTokenStream(lexer))
    parser.removeErrorListeners()
    parser.addErrorListener(_listener())
    if sll:
        parser._interp.predictionMode = PredictionMode.SLL
        parser._errHandler = BailErrorStrategy()
    return parser.program()


def parse_program(text: str):
    """The openqasm3 AST of `text`; _Syntax(line, column, message) at the first syntax error."""
    from antlr4.error.Errors import ParseCancellationException
    from openqasm3.parser import QASMNodeVisitor

    if not text.strip():
        raise _Syntax(1, 0, "empty file; expected an OpenQASM program")
    try:
        return QASMNodeVisitor().visitProgram(_parse_tree(text, sll=True))
    except (ParseCancellationException, _Syntax):
        pass  # SLL gave up: full LL decides, and names the first real error
    return QASMNodeVisitor().visitProgram(_parse_tree(text, sll=False))


def braket_to_openqasm(text: str) -> str:
    """Rename Braket's built-in gates to stdgates.inc names so Qiskit's readers can read the file."""
    first, rest = text.split("\n", 1) if "\n" in text else (text, "")
    pattern = re.compile(r"^(\s*)(" + "|".join(map(re.escape, _BRAKET_TO_QASM)) + r")\b", re.M)
    rest = pattern.sub(lambda m: m.group(1) + _BRAKET_TO_QASM[m.group(2)], rest)
    return f'{first}\ninclude "stdgates.inc";\n{rest}'


@contextmanager
def _quiet():
    """The Rust reader prints its diagnostics on the terminal; the grammar reader reports instead."""
    import sys
    for stream in (sys.stdout, sys.stderr):
        stream.flush()
    with tempfile.TemporaryFile() as sink:
        saved = [os.dup(1), os.dup(2)]
        os.dup2(sink.fileno(), 1)
        os.dup2(sink.fileno(), 2)
        try:
            yield
        finally:
            for fd, copy in zip((1, 2), saved):
                os.dup2(copy, fd)
                os.close(copy)


def _code(text: str) -> str:
    return "\n".join(line for line in text.splitlines() if not line.lstrip().startswith("//"))


def _rust(text: str):
    import qiskit.qasm3

    with warnings.catch_warnings(), _quiet():
        warnings.simplefilter("ignore")  # ExperimentalWarning
        return qiskit.qasm3.loads_experimental(text)


def _grammar(text: str, file):
    import qiskit_qasm3_import

    try:
        program = parse_program(text)
    except _Syntax as exc:
        raise InputError(f"not valid OpenQASM 3 (column {exc.column + 1}): {exc.message}",
                         file=file, line=exc.line) from None
    except Exception as exc:  # the AST builder rejects some constructs
        raise InputError(f"not valid OpenQASM 3: {exc}", file=file) from None
    try:
        return qiskit_qasm3_import.convert(program)
    except Exception as exc:  # the importer raises several unrelated types; most start "line,column:"
        found = _LINE.match(str(exc))
        raise InputError(f"not readable by qiskit-qasm3-import: {exc}", file=file,
                         line=int(found.group(1)) if found else None) from None


def _qasm2(text: str, file):
    import qiskit.qasm2

    if not text.strip():
        raise InputError("empty file; expected an OpenQASM 2 program", file=file, line=1)
    try:
        return qiskit.qasm2.loads(text, custom_instructions=qiskit.qasm2.LEGACY_CUSTOM_INSTRUCTIONS)
    except Exception as exc:  # QASM2ParseError: "<input>:line,column: message"
        found = re.search(r":(\d+),(\d+):", str(exc))
        raise InputError(f"not valid OpenQASM 2: {exc}", file=file,
                         line=int(found.group(1)) if found else None) from None


def qasm_text_to_circuit(text: str, target: str = "openqasm", *, file: str | None = None,
                         reader: str = "auto"):
    """A Qiskit circuit; `reader` forces one path ('rust' or 'grammar') for tests and benchmarks."""
    if reader not in READERS:
        raise ValueError(f"unknown reader {reader!r}; expected one of {READERS}")
    if target == "qasm2" or text.lstrip().startswith("OPENQASM 2"):
        return _qasm2(text, file)
    if not text.strip():
        raise InputError("empty file; expected an OpenQASM 3 program", file=file, line=1)
    if target == "braket":
        text = braket_to_openqasm(text)
    if reader == "rust" or (reader == "auto" and "@" not in _code(text)):
        try:
            return _rust(text)
        except BaseException as exc:  # refused (pyo3 panics are BaseException): the grammar decides
            if reader == "rust" or isinstance(exc, (KeyboardInterrupt, SystemExit)):
                raise
    return _grammar(text, file)


def load_qasm_circuit(path, target: str = "openqasm", *, reader: str = "auto"):
    """Parse one QASM file; InputError naming the file (and line) if it cannot be read or parsed."""
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read QASM file: {exc}", file=str(path)) from None
    return qasm_text_to_circuit(text, target, file=str(path), reader=reader)
