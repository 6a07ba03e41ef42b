"""The walk a scene defines: direction tables, materials (scattering matrices), normals, pixels."""

__all__: list[str] = []
