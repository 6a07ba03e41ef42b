"""The inert scene description: what the file says, validated, with nothing derived yet."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from qrmc.compile.walk.directions import DirectionTable
from qrmc.files.manifest import CHANNELS

__all__ = ["Material", "PixelSpec", "Scene", "MATERIAL_KINDS", "CHANNELS"]

MATERIAL_KINDS = ("air", "lambertian", "specular")


@dataclass(frozen=True)
class Material:
    name: str
    kind: str  # one of MATERIAL_KINDS
    reflectance: tuple[float, float, float]
    emission: tuple[float, float, float]

    @property
    def is_surface(self) -> bool:
        return self.kind != "air"


@dataclass(frozen=True)
class PixelSpec:
    """Which oracles to build: 'lightmap' (every cell) or an explicit list of cells."""

    kind: str  # "lightmap", "cells" or "camera"
    cells: tuple[tuple[int, ...], ...] = ()
    camera: object = None  # a walk.camera.Camera for kind "camera"


@dataclass(frozen=True)
class Scene:
    name: str
    source: str
    size: tuple[int, ...]  # voxels per axis (x, y[, z]); each a power of two
    steps: int
    directions: DirectionTable
    materials: tuple[Material, ...]
    grid: np.ndarray  # material index per voxel, indexed [x, y(, z)]
    normal_overrides: dict[tuple[int, ...], tuple[float, ...]]
    pixels: PixelSpec
    lines: dict[str, int] = field(default_factory=dict)  # field -> line, for errors found later
    evaluation: str | None = None  # camera pixels: "quantum", "emulated", or None (chosen by size)
    paths: int | None = None  # emulated evaluation: sampled paths per hit

    @property
    def dims(self) -> int:
        return len(self.size)

    def material_at(self, cell: tuple[int, ...]) -> Material:
        return self.materials[int(self.grid[cell])]
