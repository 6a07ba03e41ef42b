"""The OpenQASM dialect both halves share: targets, profiles, writer (openqasm3 AST and printer), reader,
gate statistics."""

from .profiles import PROFILES, for_profile
from .targets import TARGETS
from .writer import build_program, emit_qasm

__all__ = ["PROFILES", "TARGETS", "for_profile", "build_program", "emit_qasm"]
