"""The pass manager: runs exactly the passes it is given, in the given order, and records them.

Each pass is one small unit with declared inputs: `needs_reach` passes get a fresh reachability
analysis of the oracle they transform (analysis never changes an oracle).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from qrmc.compile.circuit.ir import Oracle
from qrmc.errors import InputError
from .compact import compact_qubits
from .constants import fold_constant_samples
from .deadcode import drop_dead_code
from .reach import reachability
from .specialize import fuse_first_coin, specialize_coins, specialize_preparations, specialize_samples

__all__ = ["PASSES", "PASS_REGISTRY", "Pass", "PassManager", "optimize", "check_pass_names"]


@dataclass(frozen=True)
class Pass:
    name: str
    run: Callable
    needs_reach: bool


PASS_REGISTRY = {p.name: p for p in (
    Pass("specialize_coins", specialize_coins, True),
    Pass("specialize_samples", specialize_samples, True),
    Pass("fuse_first_coin", fuse_first_coin, True),
    Pass("specialize_preparations", specialize_preparations, True),
    Pass("fold_constant_samples", fold_constant_samples, False),
    Pass("drop_dead_code", drop_dead_code, False),
    Pass("compact_qubits", compact_qubits, False),
)}

PASSES = tuple(PASS_REGISTRY)  # the default sequence


def check_pass_names(names, field: str = "passes") -> tuple[str, ...]:
    """The names as a tuple; an unknown or repeated name is bad input."""
    names = tuple(names)
    for n in names:
        if n not in PASS_REGISTRY:
            raise InputError(f"unknown pass '{n}'; expected some of: {', '.join(PASS_REGISTRY)}", field=field)
    if len(set(names)) != len(names):
        raise InputError("a pass is listed twice", field=field)
    return names


class PassManager:
    """Runs the named passes in order; `run` returns the oracle with `facts.passes_run` set."""

    def __init__(self, names=PASSES):
        self.names = check_pass_names(names)

    def run(self, oracle: Oracle, memo: dict | None = None) -> Oracle:
        """`memo`: a reachability memo (passes.reach) shared by the oracles of one scene or pixel."""
        for name in self.names:
            p = PASS_REGISTRY[name]
            oracle = p.run(oracle, reachability(oracle, memo)) if p.needs_reach else p.run(oracle)
        return oracle.with_facts(passes_run=oracle.facts.passes_run + self.names)


def optimize(oracle: Oracle, passes=PASSES) -> Oracle:
    return PassManager(passes).run(oracle)
