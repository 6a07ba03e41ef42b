"""Amplitude estimators: given a sampler of Q^k A, estimate a = Pr(objective qubit = 1).

Estimators see only `Sampler.sample(k, shots) -> ones`; a run's cost is
sum(shots·(2k+1)) oracle calls, bounded by a `Budget`.  See docs/estimators.md.
"""
from __future__ import annotations

from .bae import BayesianAE
from .chebyshev import ChebyshevAE
from .base import Budget, CircuitLog, Estimate, Estimator, ExactSampler, Sampler, circuit_cost
from .fae import FasterAE
from .iqae import IterativeAE
from .mlae import MaximumLikelihoodAE
from .montecarlo import MonteCarlo

# Sound at every amplitude swept, with the lowest worst-case C and alias tail over
# 1,000 seeds at 10³ and 10⁴ calls (bae's: C 26, 811 σ/N; docs/estimators.md).
DEFAULT_ESTIMATOR = "chebae"

ESTIMATORS: dict[str, type[Estimator]] = {
    "bae": BayesianAE,
    "chebae": ChebyshevAE,
    "fae": FasterAE,
    "iqae": IterativeAE,
    "mlae": MaximumLikelihoodAE,
    "mc": MonteCarlo,
}


def make_estimator(name: str, **options) -> Estimator:
    """Build a registered estimator, e.g. make_estimator("mlae", shots=4)."""
    try:
        cls = ESTIMATORS[name.lower()]
    except KeyError:
        raise ValueError(f"unknown estimator {name!r}; choose from {sorted(ESTIMATORS)}") from None
    return cls(**options)


__all__ = [
    "BayesianAE",
    "Budget",
    "ChebyshevAE",
    "CircuitLog",
    "DEFAULT_ESTIMATOR",
    "ESTIMATORS",
    "Estimate",
    "Estimator",
    "ExactSampler",
    "FasterAE",
    "IterativeAE",
    "MaximumLikelihoodAE",
    "MonteCarlo",
    "Sampler",
    "circuit_cost",
    "make_estimator",
]
