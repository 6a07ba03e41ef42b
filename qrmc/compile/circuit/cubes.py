"""Boolean covers: which position bits a gate must be controlled on.

A cube is (mask, value): it holds for the points p with p & mask == value.  `cover` finds disjoint
(on the cared-for points) cubes that hold on every ON point and on no OFF point; points in neither
set are don't-cares, which is how reachability shrinks the controls.
"""

from __future__ import annotations

__all__ = ["cover", "cube_literals", "cube_points"]


def _valid(mask: int, value: int, off: frozenset, taken: set) -> bool:
    return not any((p & mask) == value for p in off) and not any((p & mask) == value for p in taken)


def cover(on, off, nbits: int) -> list[tuple[int, int]]:
    """Greedy expansion: grow each uncovered ON point's cube by dropping literals while it stays valid."""
    on = sorted(set(on))
    off = frozenset(off)
    full = (1 << nbits) - 1
    cubes: list[tuple[int, int]] = []
    covered: set[int] = set()
    for seed in on:
        if seed in covered:
            continue
        others = set(on) - covered - {seed}
        mask, value = full, seed
        # cubes must not double-cover an ON point that an earlier cube already covers
        taken = covered
        improved = True
        while improved:
            improved = False
            best = None
            for b in range(nbits):
                if not mask >> b & 1:
                    continue
                m2 = mask & ~(1 << b)
                v2 = value & m2
                if _valid(m2, v2, off, taken):
                    gain = sum(1 for p in others if (p & m2) == v2)
                    if best is None or gain > best[0]:
                        best = (gain, m2, v2)
            if best is not None:
                _, mask, value = best
                improved = True
        cubes.append((mask, value))
        covered |= {p for p in on if (p & mask) == value}
    return cubes


def cube_literals(mask: int, value: int, qubits) -> tuple[tuple[int, int], ...]:
    return tuple((q, value >> b & 1) for b, q in enumerate(qubits) if mask >> b & 1)


def cube_points(mask: int, value: int, nbits: int):
    return [p for p in range(1 << nbits) if (p & mask) == value]
