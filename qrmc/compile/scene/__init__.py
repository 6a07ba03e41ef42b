"""Scene description: YAML in, an inert, validated Scene out."""

from .loader import load_scene
from .description import CHANNELS, MATERIAL_KINDS, Material, PixelSpec, Scene

__all__ = ["load_scene", "Scene", "Material", "PixelSpec", "CHANNELS", "MATERIAL_KINDS"]
