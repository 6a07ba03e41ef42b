"""Simulators behind one interface: Qiskit Aer (statevector, CPU or GPU) and MQT DDSim (decision
diagrams), and the rule that picks one per oracle."""

from .aer import PARALLEL_THRESHOLD, AerSimulatorBackend, aer_devices, aer_ready
from .interface import Simulator
from .ddsim import DDSimBackend, DDState, ddsim_available
from .choice import (AUTO_DDSIM_CIRCUIT_QUBITS, AUTO_DDSIM_QUBITS, BACKENDS, DEVICES, aer_device,
                     check_backend, choose_backend, make_simulator, set_worker_threads, threads_per_worker, worker_threads)

__all__ = ["Simulator", "AerSimulatorBackend", "aer_ready", "aer_devices", "PARALLEL_THRESHOLD",
           "DDSimBackend", "DDState", "ddsim_available", "BACKENDS", "DEVICES", "AUTO_DDSIM_QUBITS",
           "AUTO_DDSIM_CIRCUIT_QUBITS", "aer_device", "check_backend", "choose_backend", "make_simulator", "set_worker_threads",
           "threads_per_worker", "worker_threads"]
