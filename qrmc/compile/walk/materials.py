"""Coin matrices (thesis §4.3.1): how a surface redirects each direction of the table.

Every coin here is a Hermitian unitary (an involution), which the circuit exploits: C = I - 2*Pi.
Matrices are d x d over the table's directions; column j is the image of direction j.
"""

from __future__ import annotations

import numpy as np

from .directions import DirectionTable

__all__ = ["CoinError", "lambertian_coin", "specular_coin", "hemispheres", "DOT_TOL"]

DOT_TOL = 1e-9


class CoinError(ValueError):
    """No unitary coin of the requested kind exists for this table and normal."""


def hemispheres(table: DirectionTable, normal: np.ndarray) -> tuple[list[int], list[int], list[int]]:
    """(incoming, outgoing, parallel) direction indices for a unit normal: dot < 0, > 0, = 0."""
    dots = table.unit @ normal
    incoming = [j for j, d in enumerate(dots) if d < -DOT_TOL]
    outgoing = [j for j, d in enumerate(dots) if d > DOT_TOL]
    parallel = [j for j, d in enumerate(dots) if abs(d) <= DOT_TOL]
    return incoming, outgoing, parallel


def _fourier(m: int) -> np.ndarray:
    k = np.arange(m)
    return np.exp(2j * np.pi * np.outer(k, k) / m) / np.sqrt(m)


def lambertian_coin(table: DirectionTable, normal: np.ndarray) -> np.ndarray:
    """Each incoming direction goes to an equal-magnitude superposition over the open outgoing hemisphere.

    With A = the first |I| columns of the |O|-point Fourier matrix (an isometry from incoming to
    outgoing), the coin on incoming (+) outgoing is [[0, A^H], [A, 1 - A A^H]], identity on parallel
    directions.  It is Hermitian and unitary; it exists only when |I| <= |O| and |O| > 0.
    """
    inc, out, _ = hemispheres(table, normal)
    if not out:
        raise CoinError("no table direction points out of the surface")
    if len(inc) > len(out):
        raise CoinError(f"{len(inc)} incoming but only {len(out)} outgoing directions: no unitary "
                        "Lambertian coin can spread every incoming direction over the outgoing ones")
    d = table.count
    coin = np.eye(d, dtype=complex)
    a = _fourier(len(out))[:, :len(inc)]
    idx_i, idx_o = np.array(inc, int), np.array(out, int)
    coin[np.ix_(idx_i, idx_i)] = 0
    coin[np.ix_(idx_o, idx_i)] = a
    coin[np.ix_(idx_i, idx_o)] = a.conj().T
    coin[np.ix_(idx_o, idx_o)] = np.eye(len(out)) - a @ a.conj().T
    coin[np.abs(coin) < 1e-14] = 0  # exact zeros where A A^H = 1 up to rounding
    return coin


def specular_coin(table: DirectionTable, normal: np.ndarray) -> np.ndarray:
    """The permutation mirroring every direction about the surface normal."""
    unit = table.unit
    d = table.count
    coin = np.zeros((d, d), dtype=complex)
    for j, u in enumerate(unit):
        r = u - 2 * (u @ normal) * normal
        hits = np.flatnonzero(np.all(np.abs(unit - r) < 1e-9, axis=1))
        if len(hits) != 1:
            raise CoinError(f"the mirror image of direction {j} {tuple(np.round(u, 6))} about the normal "
                            "is not in the direction table")
        coin[hits[0], j] = 1
    return coin
