"""Samplers the estimators draw from: `exact` (the exact distribution of Q^k A from one simulation of A)
or `circuit` (Q^k A built and run with shots, as hardware would)."""

from __future__ import annotations

from collections import OrderedDict

import numpy as np

from .estimators import ExactSampler
from .estimators.base import check_dilution
from .grover import diluted_oracle, grover_operator, repeat

__all__ = ["GroverCircuits", "CircuitSampler", "ExactSampler", "MODES", "STATE_CACHE_BYTES"]

MODES = ("exact", "circuit")
STATE_CACHE_BYTES = 256 * 2**20  # per oracle: 128 statevectors of 17 qubits
DILUTED_KEPT = 2  # diluted oracles (prepared circuits, no states) kept per oracle


class GroverCircuits:
    """Runs Q^k A with shots for one oracle; shared by every pixel (and seed) with that oracle.

    Noiseless runs keep the statevector |psi_k> = Q^k A|0...0> of each k run so far and reach a
    larger k by applying Q^(k - k') to the largest kept |psi_k'>: the same gates on the same state,
    so the shots come from exactly the distribution of Q^k A run from |0...0>, at the cost of
    k - k' Grover iterations instead of k.  With a noise model (or reuse_states=False) every circuit
    is the whole Q^k A from |0...0>, as a device runs it.
    """

    def __init__(self, simulator, oracle, objective: int, *, reuse_states: bool | None = None,
                 max_state_bytes: int = STATE_CACHE_BYTES):
        self.simulator = simulator
        self.oracle = oracle  # already simulator-ready
        self.objective = objective
        self.q = simulator.prepare_repeated(grover_operator(oracle, objective))
        noiseless = getattr(simulator, "noise_model", None) is None
        self.reuse_states = noiseless if reuse_states is None else bool(reuse_states and noiseless)
        self.max_states = max(1, max_state_bytes // (16 * 2**oracle.num_qubits))
        self._states: OrderedDict[int, np.ndarray] = OrderedDict()
        self._circuits: dict[int, object] = {}
        self._diluted: OrderedDict[tuple[float, int], GroverCircuits] = OrderedDict()
        self.iterations = 0  # Grover iterations simulated, for benchmarks (diluted ones included)

    def kept_states(self) -> dict[int, np.ndarray]:
        """The statevectors Q^k A|0...0> kept so far, by k."""
        return dict(self._states)

    def _from_zero(self, k: int):
        return self.oracle.compose(repeat(self.q, k), copy=False)

    def ones(self, k: int, shots: int, seed: int) -> int:
        if not self.reuse_states:
            if k not in self._circuits:
                self._circuits[k] = self._from_zero(k)
            self.iterations += k
            ones, _ = self.simulator.run(self._circuits[k], self.objective, shots, seed)
            return ones
        start = max((j for j in self._states if j <= k), default=None)
        if start is None:
            tail, initial, steps = self._from_zero(k), None, k
        else:
            tail, initial, steps = repeat(self.q, k - start), self._states[start], k - start
            self._states.move_to_end(start)
        self.iterations += steps
        ones, state = self.simulator.run(tail, self.objective, shots, seed, initial=initial,
                                         keep_state=steps > 0 or start is None)
        if state is not None:
            self._states[k] = state
            while len(self._states) > self.max_states:
                self._states.popitem(last=False)
        return ones


    def diluted(self, scale: float, good: int) -> GroverCircuits:
        """The circuits Q^k A_s of the diluted oracle (`grover.diluted_oracle`), for the DILUTED_KEPT
        most recent (scale, good).  Each runs from |0...0> and keeps no state: chebae's scales come
        from the hull of the moment, so no later round would start from one (k iterations a round)."""
        key = (float(scale), int(good))
        if key not in self._diluted:
            oracle, objective = diluted_oracle(self.oracle, self.objective, scale, good)
            self._diluted[key] = GroverCircuits(self.simulator, self.simulator.prepare(oracle), objective,
                                                reuse_states=False)
            while len(self._diluted) > DILUTED_KEPT:
                self._diluted.popitem(last=False)
        self._diluted.move_to_end(key)
        return self._diluted[key]

    def ones_diluted(self, k: int, shots: int, seed: int, scale: float, good: int) -> int:
        circuits = self.diluted(scale, good)
        before = circuits.iterations
        ones = circuits.ones(k, shots, seed)
        self.iterations += circuits.iterations - before
        return ones


class CircuitSampler:
    """Each call runs Q^k A for `shots` shots with its own seed, spawned from the pixel's stream."""

    def __init__(self, circuits: GroverCircuits, seed_seq: np.random.SeedSequence):
        self.circuits = circuits
        self.seed_seq = seed_seq

    def sample(self, k: int, shots: int) -> int:
        (child,) = self.seed_seq.spawn(1)
        seed = int(child.generate_state(1, dtype=np.uint32)[0])
        return self.circuits.ones(k, shots, seed)

    def sample_diluted(self, k: int, shots: int, scale: float, good: int) -> int:
        check_dilution(scale, good)
        (child,) = self.seed_seq.spawn(1)
        seed = int(child.generate_state(1, dtype=np.uint32)[0])
        return self.circuits.ones_diluted(k, shots, seed, scale, good)
