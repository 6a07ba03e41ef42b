"""Shared interface: results, samplers, budgets and the oracle-call ledger."""
from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import asdict, dataclass
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np

from .angles import angle_from_amplitude, circuit_probability
from .posterior import GridPosterior, mode_note

__all__ = ["check_dilution", "circuit_cost", "Estimate", "Sampler", "ExactSampler", "Budget", "CircuitLog", "Estimator"]

# (k, shots, ones) for Q^k A; (k, shots, ones, scale, good) for Q^k A_s of the diluted oracle
# (`grover.diluted_oracle`), which costs the same calls.
Record = tuple


def circuit_cost(k: int, shots: int) -> int:
    """Oracle calls of `shots` runs of Q^k A: each Q holds A and A†, plus the first A."""
    return shots * (2 * k + 1)


@dataclass(frozen=True)
class Estimate:
    value: float
    ci_low: float
    ci_high: float
    oracle_calls: int
    records: tuple[Record, ...]
    estimator: str
    confidence: float
    notes: tuple[str, ...] = ()  # run-time warnings, e.g. an interval widened at a small budget

    def __post_init__(self):
        numbers = (self.value, self.ci_low, self.ci_high)
        if not all(math.isfinite(x) for x in numbers):
            raise ValueError(f"non-finite estimate {numbers}")
        if not 0.0 <= self.ci_low <= self.value <= self.ci_high <= 1.0:
            raise ValueError(f"need 0 <= ci_low <= value <= ci_high <= 1, got {numbers}")
        if any(len(r) not in (3, 5) for r in self.records):
            raise ValueError("records are (k, shots, ones) or (k, shots, ones, scale, good)")
        if self.oracle_calls != sum(circuit_cost(r[0], r[1]) for r in self.records):
            raise ValueError("oracle_calls does not match the records")

    @property
    def half_width(self) -> float:
        return (self.ci_high - self.ci_low) / 2

    def to_dict(self) -> dict:
        out = asdict(self)
        out["records"] = [list(r) for r in self.records]
        out["notes"] = list(self.notes)
        return out


@runtime_checkable
class Sampler(Protocol):
    """Runs Q^k A `shots` times and returns how often the objective qubit read 1.

    A sampler may also offer `sample_diluted(k, shots, scale, good)`: the same for Q^k A_s of the
    diluted oracle (`grover.diluted_oracle`); chebae uses it where present (`dilute=True`)."""

    def sample(self, k: int, shots: int) -> int: ...


def check_dilution(scale: float, good: int) -> None:
    if not (isinstance(scale, (float, np.floating)) and 0.0 < scale < 1.0) or good not in (0, 1) \
            or isinstance(good, bool):
        raise ValueError(f"a diluted circuit needs 0 < scale < 1 (a float) and good in {{0, 1}}, got {scale!r}, {good!r}")


class ExactSampler:
    """Ideal device: Binomial(shots, sin²((2k+1)θ)) with θ = asin(√a).

    Every call spawns a fresh child of the seed sequence, so each circuit has its own
    independent stream while the whole run stays reproducible from one seed.
    """

    def __init__(self, a: float, seed_seq: np.random.SeedSequence | int | None = None):
        if not math.isfinite(a) or not -1e-12 <= a <= 1 + 1e-12:
            raise ValueError(f"a must lie in [0, 1], got {a}")
        self.a = min(max(float(a), 0.0), 1.0)
        self.theta = math.atan2(math.sqrt(self.a), math.sqrt(1.0 - self.a))
        self._t = angle_from_amplitude(self.a)
        if not isinstance(seed_seq, np.random.SeedSequence):
            seed_seq = np.random.SeedSequence(seed_seq)
        self.seed_seq = seed_seq

    def probability(self, k: int, scale: float = 1.0, good: int = 1) -> float:
        return float(circuit_probability(k, self._t, scale, good))

    def sample(self, k: int, shots: int) -> int:
        rng = np.random.default_rng(self.seed_seq.spawn(1)[0])
        return int(rng.binomial(shots, self.probability(k)))

    def sample_diluted(self, k: int, shots: int, scale: float, good: int) -> int:
        check_dilution(scale, good)
        rng = np.random.default_rng(self.seed_seq.spawn(1)[0])
        return int(rng.binomial(shots, self.probability(k, scale, good)))


@dataclass(frozen=True)
class Budget:
    """Stop at CI half-width <= epsilon or before exceeding max_oracle_calls."""

    epsilon: float | None = None
    max_oracle_calls: int | None = None
    confidence: float = 0.95

    def __post_init__(self):
        if self.epsilon is None and self.max_oracle_calls is None:
            raise ValueError("set epsilon, max_oracle_calls or both")
        if self.epsilon is not None and not 0.0 < self.epsilon < 1.0:
            raise ValueError(f"epsilon must lie in (0, 1), got {self.epsilon}")
        if self.max_oracle_calls is not None:
            calls = self.max_oracle_calls
            if isinstance(calls, bool) or int(calls) != calls or calls < 1:
                raise ValueError(f"max_oracle_calls must be an integer >= 1, got {calls}")
            object.__setattr__(self, "max_oracle_calls", int(calls))
        if not 0.0 < self.confidence < 1.0:
            raise ValueError(f"confidence must lie in (0, 1), got {self.confidence}")

    @property
    def alpha(self) -> float:
        return 1.0 - self.confidence

    def level_bound(self, ratio: float) -> int:
        """Most levels a schedule whose n = 2k+1 grows by `ratio` per level can reach:
        n stays below the call budget (one shot must fit) and below π/(4ε), past which
        an interval narrow enough for that n is already below 2ε wide."""
        caps = []
        if self.max_oracle_calls is not None:
            caps.append(float(self.max_oracle_calls))
        if self.epsilon is not None:
            caps.append(math.pi / (4 * self.epsilon))
        return max(1, math.ceil(math.log(max(min(caps), 1.0)) / math.log(ratio)) + 1)

    def reached(self, half_width: float) -> bool:
        return self.epsilon is not None and half_width <= self.epsilon


class CircuitLog:
    """Runs circuits through a sampler, records them and enforces the call budget."""

    def __init__(self, sampler: Sampler, budget: Budget):
        self.sampler = sampler
        self.budget = budget
        self.records: list[Record] = []
        self.oracle_calls = 0

    def remaining(self) -> float:
        if self.budget.max_oracle_calls is None:
            return math.inf
        return self.budget.max_oracle_calls - self.oracle_calls

    def affordable_shots(self, k: int, wanted: int) -> int:
        """Shots of Q^k A (at most `wanted`) that still fit the budget."""
        left = self.remaining()
        return wanted if left == math.inf else int(min(wanted, left // (2 * k + 1)))

    def run(self, k: int, shots: int, scale: float = 1.0, good: int = 1) -> int:
        """Shots of Q^k A, or of Q^k A_s for (scale, good) other than (1, 1): the sampler's
        `sample_diluted`."""
        k, shots = int(k), int(shots)
        if k < 0 or shots < 1:
            raise ValueError(f"need k >= 0 and shots >= 1, got k={k}, shots={shots}")
        cost = circuit_cost(k, shots)
        if cost > self.remaining():
            raise RuntimeError("circuit would exceed max_oracle_calls")  # estimator bug
        plain = scale == 1.0 and good == 1
        if not plain:
            check_dilution(scale, good)
        ones = self.sampler.sample(k, shots) if plain else self.sampler.sample_diluted(k, shots, scale, good)
        if isinstance(ones, bool) or int(ones) != ones or not 0 <= ones <= shots:
            raise ValueError(f"sampler returned {ones!r} ones for {shots} shots")
        self.records.append((k, shots, int(ones)) if plain else (k, shots, int(ones), float(scale), int(good)))
        self.oracle_calls += cost
        return int(ones)

    def result(self, value: float, low: float, high: float, name: str, notes=(), posterior=None) -> Estimate:
        """The Estimate of these records; `posterior` (a GridPosterior of them, uniform prior)
        saves rebuilding it for the note on separate modes."""
        # Clamp only rounding-level excursions; the estimators keep the order themselves.
        value = min(max(float(value), 0.0), 1.0)
        low = min(max(float(low), 0.0), value)
        high = max(min(float(high), 1.0), value)
        if any(r[0] for r in self.records):  # A alone (k = 0), diluted or not, has one mode
            post = posterior if posterior is not None else GridPosterior.from_records(self.records)
            note = mode_note(post, value, self.budget.confidence, name)
            notes = tuple(notes) + ((note,) if note else ())
        return Estimate(value, low, high, self.oracle_calls, tuple(self.records), name,
                        self.budget.confidence, tuple(notes))


class Estimator(ABC):
    """An amplitude estimator: deterministic given the sampler's random stream."""

    name: ClassVar[str]
    # Raised whenever a change makes one seed give another estimate under the same options: a
    # resumed run recomputes the results of another design instead of mixing two (results
    # written before the field existed count as design 1).
    design: ClassVar[int] = 1

    @abstractmethod
    def estimate(self, sampler: Sampler, budget: Budget) -> Estimate: ...
