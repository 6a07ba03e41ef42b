"""Targets: which gate names a file uses, per consumer family."""

from __future__ import annotations

__all__ = ["TARGETS", "GATE_NAMES"]

TARGETS = ("openqasm", "braket")

# Qiskit name -> (openqasm name, braket name); None: not a Braket built-in
GATE_NAMES = {
    "u": ("U", "U"), "x": ("x", "x"), "y": ("y", "y"), "z": ("z", "z"), "h": ("h", "h"),
    "s": ("s", "s"), "sdg": ("sdg", "si"), "t": ("t", "t"), "tdg": ("tdg", "ti"),
    "rx": ("rx", "rx"), "ry": ("ry", "ry"), "rz": ("rz", "rz"), "p": ("p", "phaseshift"),
    "cx": ("cx", "cnot"), "cz": ("cz", "cz"), "cy": ("cy", "cy"), "cp": ("cp", "cphaseshift"),
    "ccx": ("ccx", "ccnot"), "swap": ("swap", "swap"), "cswap": ("cswap", "cswap"),
    "crx": ("crx", None), "cry": ("cry", None), "crz": ("crz", None), "ch": ("ch", None),
    "sx": ("sx", "v"), "sxdg": ("sxdg", "vi"), "id": ("id", "i"),
}
