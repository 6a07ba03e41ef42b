"""The runner: reads compile folders (manifest + QASM) only, simulates, estimates, writes results."""

from .runner import RunSettings, RunSummary, run_folder

__all__ = ["RunSettings", "RunSummary", "run_folder"]
