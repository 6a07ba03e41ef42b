"""Targets: which dialect and gate names a file uses, per consumer family."""

from __future__ import annotations

__all__ = ["TARGETS", "GATE_NAMES", "gate_name", "needs_portable"]

# openqasm: OpenQASM 3 with stdgates.inc names only (u3, not the built-in U: Qiskit's Rust reader and
#           several others know only stdgates); braket: Amazon Braket's built-in names, no include;
# qasm2:    OpenQASM 2.0 with qelib1.inc (tket, qiskit.qasm2, older toolchains).
TARGETS = ("openqasm", "braket", "qasm2")

# Qiskit name -> (openqasm / qasm2 name, braket name); None: not a Braket built-in
GATE_NAMES = {
    "u": ("u3", "U"), "u3": ("u3", "U"), "x": ("x", "x"), "y": ("y", "y"), "z": ("z", "z"),
    "h": ("h", "h"), "s": ("s", "s"), "sdg": ("sdg", "si"), "t": ("t", "t"), "tdg": ("tdg", "ti"),
    "rx": ("rx", "rx"), "ry": ("ry", "ry"), "rz": ("rz", "rz"), "p": ("p", "phaseshift"),
    "cx": ("cx", "cnot"), "cz": ("cz", "cz"), "cy": ("cy", "cy"), "cp": ("cp", "cphaseshift"),
    "ccx": ("ccx", "ccnot"), "swap": ("swap", "swap"), "cswap": ("cswap", "cswap"),
    "crx": ("crx", None), "cry": ("cry", None), "crz": ("crz", None), "ch": ("ch", None),
    "sx": ("sx", "v"), "sxdg": ("sxdg", "vi"), "id": ("id", "i"),
}

# qelib1.inc lacks these stdgates names
_NOT_IN_QELIB1 = {"p", "cp", "sx", "sxdg", "cswap"}


def gate_name(name: str, target: str) -> str | None:
    """The target's name for a Qiskit gate, or None when the target has no such gate."""
    pair = GATE_NAMES.get(name)
    if pair is None:
        return None
    if target == "braket":
        return pair[1]
    if target == "qasm2" and name in _NOT_IN_QELIB1:
        return None
    return pair[0]


def needs_portable(target: str) -> bool:
    """braket and qasm2 take no gate modifiers: only the portable profile fits them."""
    return target in ("braket", "qasm2")
