"""Discretized BRDFs: the column-(sub)stochastic transition matrix p(o|i) of each material over the table.

P[o, i] = p(o | i) is the probability that a walker travelling along direction i leaves along o; the
column deficit 1 - sum_o P[o, i] is absorption.  With equal-weight table bins, p(o|i) stands for
f(-i, o) |cos o| (f the BRDF, both arguments pointing away from the surface), so BRDF reciprocity
f(a, b) = f(b, a) reads, for every incoming i (u_i . n < 0) and outgoing o (u_o . n > 0):

    p(o | i) |cos i| = p(-i | -o) |cos o|          (the reversed path: travel along -o, leave along -i)

Columns of non-incoming directions are "below the surface" (thesis §6.2): any stochastic choice works.
The new materials pass them through unchanged (identity); a tabulated matrix gives them explicitly.
"""

from __future__ import annotations

import numpy as np

from .directions import DirectionTable
from .materials import hemispheres

__all__ = ["ScatterError", "coin_probabilities", "cosine_lambertian", "phong_glossy", "check_matrix",
           "check_reciprocity", "reverse_index", "PROBABILITY_FLOOR", "TOL"]

# |C|^2 at or below this is exactly zero (rounding residue of the Lambertian coin's zero block)
PROBABILITY_FLOOR = 1e-24
TOL = 1e-9


class ScatterError(ValueError):
    """A discretized BRDF that cannot be honoured (message says why; the caller names the field)."""


def coin_probabilities(coin: np.ndarray) -> np.ndarray:
    """|C[o, i]|^2 with rounding residue removed and each (unit) column renormalised exactly."""
    p = np.abs(np.asarray(coin)) ** 2
    p[p <= PROBABILITY_FLOOR] = 0.0
    sums = p.sum(axis=0)
    if np.any(np.abs(sums - 1.0) > TOL):
        raise ScatterError("a coin is not unitary: the probabilities of some column do not sum to 1")
    return p / sums


def cosine_lambertian(table: DirectionTable, normal: np.ndarray) -> np.ndarray:
    """p(o|i) = cos o / sum_{o' in O} cos o' for incoming i and outgoing o (f constant: reciprocal)."""
    inc, out, _ = hemispheres(table, normal)
    if not out:
        raise ScatterError("no table direction points out of the surface")
    p = np.eye(table.count)
    cos = table.unit[out] @ normal
    for i in inc:
        p[:, i] = 0.0
        p[out, i] = cos / cos.sum()
    return p


def phong_glossy(table: DirectionTable, normal: np.ndarray, exponent: float) -> np.ndarray:
    """Reciprocal Phong lobe: p(o|i) = k max(0, u_o . r_i)^e cos o, r_i = u_i - 2 (u_i . n) n.

    u_o . r_i is symmetric under path reversal, so f is reciprocal; one scale k for the whole matrix
    (the largest incoming column sums to exactly 1) keeps it so, and the other columns absorb the rest.
    """
    inc, out, _ = hemispheres(table, normal)
    if not out:
        raise ScatterError("no table direction points out of the surface")
    unit = table.unit
    p = np.eye(table.count)
    lobe = np.zeros((table.count, table.count))
    for i in inc:
        r = unit[i] - 2 * (unit[i] @ normal) * normal
        dots = unit[out] @ r
        lobe[out, i] = np.where(dots > TOL, np.clip(dots, 0, 1) ** exponent, 0.0) * (unit[out] @ normal)
    k = lobe.sum(axis=0).max()
    if k <= 0:
        raise ScatterError("the glossy lobe misses every outgoing direction of the table")
    for i in inc:
        p[:, i] = lobe[:, i] / k
    return p


def check_matrix(p: np.ndarray, d: int) -> None:
    """Shape d x d, entries >= 0, every column (incoming direction) sums to <= 1."""
    if p.shape != (d, d):
        raise ScatterError(f"expected a {d} x {d} matrix (one row per direction of the table), got "
                           f"{p.shape[0]} x {p.shape[1] if p.ndim > 1 else 0}")
    if not np.all(np.isfinite(p)) or np.any(p < 0):
        i, o = map(int, np.argwhere(~(p >= 0))[0][::-1])
        raise ScatterError(f"row {i} (incoming direction {i}), entry {o}: probabilities must be >= 0")
    sums = p.sum(axis=0)
    if np.any(sums > 1 + TOL):
        i = int(np.argmax(sums))
        raise ScatterError(f"row {i} (incoming direction {i}) sums to {sums[i]:.6g} > 1: a surface cannot "
                           "reflect more energy than arrives (the deficit below 1 is absorption)")


def reverse_index(table: DirectionTable) -> np.ndarray:
    """rev[j] = the index of -u_j in the table, or -1 when the table lacks it."""
    unit = table.unit
    rev = np.full(table.count, -1)
    for j, u in enumerate(unit):
        hits = np.flatnonzero(np.all(np.abs(unit + u) < 1e-9, axis=1))
        if len(hits):
            rev[j] = hits[0]
    return rev


def check_reciprocity(table: DirectionTable, normal: np.ndarray, p: np.ndarray) -> None:
    """p(o|i) |cos i| = p(-i|-o) |cos o| for every incoming i and outgoing o (module docstring)."""
    inc, out, _ = hemispheres(table, normal)
    rev = reverse_index(table)
    cos = np.abs(table.unit @ normal)
    for i in inc:
        for o in out:
            if rev[i] < 0 or rev[o] < 0:
                if p[o, i] > TOL:
                    missing = i if rev[i] < 0 else o
                    raise ScatterError(f"direction {missing} has no reverse in the table, so the reversed "
                                       "path of p(o|i) cannot be checked for reciprocity")
                continue
            a, b = p[o, i] * cos[i], p[rev[i], rev[o]] * cos[o]
            if abs(a - b) > TOL * max(1.0, abs(a), abs(b)):
                raise ScatterError(
                    f"not reciprocal: p({o}|{i}) |cos {i}| = {a:.6g} but the reversed path has "
                    f"p({rev[i]}|{rev[o]}) |cos {o}| = {b:.6g} (row {i} entry {o} against row {rev[o]} "
                    f"entry {rev[i]}; the BRDF f(-i, o) = p(o|i) / |cos o| must be symmetric)")
