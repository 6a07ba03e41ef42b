"""Passes over the oracle IR.  Analysis passes return facts and never change the oracle;
transformation passes return a new oracle and never record statistics."""

from .manager import PASSES, PassManager, optimize
from .reach import Reach, reachability

__all__ = ["PASSES", "PassManager", "optimize", "Reach", "reachability"]
