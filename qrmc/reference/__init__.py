"""Classical references for the quantum ray marcher: the same walk, read with probabilities.

* exponential: the exact expectation over every branch of the walk (a dynamic program equivalent to
  enumerating all d**s branches); the thesis' "tracing exponential rays classically" (Fig. 5.1b).
* montecarlo: N sampled random walks per pixel and channel, seeded per pixel and channel.
* pathtrace: physical light transport in the same voxel scene (continuous directions, exact traversal,
  unsnapped normals, cosine-weighted Lambertian, B bounces): how far the discretization is from it.
"""

from __future__ import annotations

import numpy as np

from .transitions import PROBABILITY_FLOOR, WalkLeftGridError
from .exponential import (exponential_expectations, exponential_lightmap, exponential_pixel,
                          exponential_probability)
from .pathtrace import pathtrace_lightmap
from .sampled_walks import montecarlo_lightmap, montecarlo_paths, montecarlo_pixel, pixel_stream
from qrmc.errors import InputError

__all__ = ["reference_lightmap", "METHODS", "pathtrace_lightmap", "exponential_lightmap", "exponential_pixel",
           "exponential_probability", "exponential_expectations", "montecarlo_lightmap",
           "montecarlo_pixel", "montecarlo_paths", "pixel_stream", "WalkLeftGridError",
           "PROBABILITY_FLOOR"]

METHODS = ("exponential", "montecarlo", "pathtrace")


def reference_lightmap(model, method: str = "exponential", *, samples: int | None = None,
                       seed=None, bounces: int = 3, lobe: str = "cosine") -> tuple[np.ndarray, np.ndarray]:
    """(values, stderr), each scene.size + (3,), NaN on cells that are not pixels.

    method="exponential": exact values; stderr is 0.0 on every pixel cell (samples and seed must be
    left out).  method="montecarlo": `samples` paths per pixel and channel from `seed` (both
    required), see sampled_walks.montecarlo_lightmap.  method="pathtrace": physical light transport with
    `bounces` bounces and a `lobe` ("cosine" or "uniform") Lambertian, see pathtrace.pathtrace_lightmap.
    """
    if method == "exponential":
        if samples is not None or seed is not None:
            raise InputError("the exponential reference is exact: it takes no samples or seed")
        values = exponential_lightmap(model)
        return values, np.where(np.isnan(values), np.nan, 0.0)
    if method == "montecarlo":
        if samples is None or seed is None:
            raise InputError("the montecarlo reference needs samples=N (paths per pixel) and seed=S")
        return montecarlo_lightmap(model, samples, seed)
    if method == "pathtrace":
        if samples is None or seed is None:
            raise InputError("the pathtrace reference needs samples=N (paths per pixel) and seed=S")
        return pathtrace_lightmap(model, samples, seed, bounces=bounces, lobe=lobe)
    raise InputError(f"unknown reference method {method!r}; expected one of: {', '.join(METHODS)}")
