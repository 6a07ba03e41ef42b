"""Which simulator runs an oracle: the --backend/--device choices, their checks, the `auto` rule and
the threads each worker gives Aer."""

from __future__ import annotations

import os

from qrmc.errors import InputError

__all__ = ["BACKENDS", "DEVICES", "AUTO_DDSIM_QUBITS", "AUTO_DDSIM_CIRCUIT_QUBITS", "check_backend",
           "choose_backend", "aer_device", "threads_per_worker", "set_worker_threads", "worker_threads", "make_simulator"]

BACKENDS = ("auto", "aer", "ddsim")
DEVICES = ("auto", "cpu", "gpu")
# `auto` runs oracles of at least this many qubits on ddsim, the rest on Aer.  Set by
# benchmarks/backends.py (docs/benchmarks.md, "Simulator backends"): on the 2-core CPU machine the two
# tie at 12 qubits (2.0 s vs 1.6 s), ddsim is 2x faster at 17 (room2d) and 10x at 19 (circle:32), and
# at 21-24 qubits Aer did not finish in 3 minutes.
AUTO_DDSIM_QUBITS = 16
# In circuit mode the rule above is wrong: Q^k A repeats the oracle, and the decision diagram grows
# with each Grover iteration.  On room2d's px_5_6_r (17 qubits) IQAE's circuit-mode estimate took
# 195 s on ddsim, 2.7 s on Aer (docs/benchmarks.md, "Circuit mode: Aer below 24 qubits").
# From 24 qubits one statevector fills the 256 MiB state cache and Aer stalled in exact mode.
AUTO_DDSIM_CIRCUIT_QUBITS = 24

_THREADS = {"n": None}  # set per worker process by the executor; None: every core of this machine


def threads_per_worker(workers: int, cores: int | None = None) -> int:
    """Aer's OpenMP threads when `workers` processes share `cores` cores: cores // workers, at least 1."""
    cores = cores if cores is not None else (os.cpu_count() or 1)
    return max(1, cores // max(1, int(workers)))


def set_worker_threads(n: int | None) -> None:
    _THREADS["n"] = None if n is None else max(1, int(n))


def worker_threads() -> int:
    return _THREADS["n"] if _THREADS["n"] is not None else threads_per_worker(1)


def aer_device(requested: str, available) -> str:
    """Aer's device name for --device: auto takes the GPU where Aer reports one; gpu insists on it."""
    requested = requested.lower()
    if requested not in DEVICES:
        raise InputError(f"unknown device '{requested}'; expected one of {', '.join(DEVICES)}", field="--device")
    has_gpu = "GPU" in tuple(available)
    if requested == "gpu" and not has_gpu:
        raise InputError("no GPU: this Aer build reports only " + ", ".join(available)
                         + " (install qiskit-aer-gpu on a CUDA machine, or use --device cpu)", field="--device")
    return "GPU" if requested == "gpu" or (requested == "auto" and has_gpu) else "CPU"


def check_backend(backend: str, device: str, noise: bool) -> None:
    """Refuse impossible combinations before any work (InputError naming the option)."""
    from .ddsim import ddsim_available
    if backend not in BACKENDS:
        raise InputError(f"unknown backend '{backend}'; expected one of {', '.join(BACKENDS)}", field="--backend")
    if device.lower() not in DEVICES:
        raise InputError(f"unknown device '{device}'; expected one of {', '.join(DEVICES)}", field="--device")
    if backend == "ddsim":
        if noise:
            raise InputError("ddsim runs no Aer noise model; use --backend aer with --noise", field="--backend")
        if device.lower() == "gpu":
            raise InputError("--device gpu is Aer's; ddsim runs on the CPU", field="--device")
        if not ddsim_available():
            raise InputError("mqt.ddsim is not installed (pip install 'qrmc[ddsim]')", field="--backend")
    if device.lower() == "gpu":
        from .aer import aer_devices
        aer_device("gpu", aer_devices())


def choose_backend(backend: str, num_qubits: int, noise: bool, *, mode: str = "exact",
                   ddsim_ok: bool | None = None) -> str:
    """The backend that runs one oracle: the explicit one, or for `auto` ddsim from AUTO_DDSIM_QUBITS
    qubits on in exact mode and from AUTO_DDSIM_CIRCUIT_QUBITS in circuit mode (Aer where a noise
    model is given or ddsim is not installed)."""
    if backend != "auto":
        return backend
    if ddsim_ok is None:
        from .ddsim import ddsim_available
        ddsim_ok = ddsim_available()
    least = AUTO_DDSIM_CIRCUIT_QUBITS if mode == "circuit" else AUTO_DDSIM_QUBITS
    return "ddsim" if (ddsim_ok and not noise and num_qubits >= least) else "aer"


def make_simulator(backend: str, *, noise_model=None, device: str = "auto", threads: int | None = None):
    if backend == "ddsim":
        from .ddsim import DDSimBackend
        return DDSimBackend()
    from .aer import AerSimulatorBackend, aer_devices
    return AerSimulatorBackend(noise_model=noise_model, threads=threads or worker_threads(),
                               device=aer_device(device, aer_devices()))
