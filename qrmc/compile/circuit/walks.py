"""Which walk an oracle encodes (scene `walk:` or `qrmc compile --walk`): one assembler per walk."""

from __future__ import annotations

from qrmc.compile.walk.walk_model import Pixel, WalkModel
from qrmc.errors import InputError
from .assemble import assemble
from .assemble_history import assemble_history

__all__ = ["assemble_walk", "validation_oracle", "require_walk_supported", "WALK_NOTES"]

WALK_NOTES = {
    "coined": "coined walk (thesis ch. 4): paths that meet interfere",
    "history": "history walk: one direction register per step, Pr(out = 1) = classical expectation / s",
    "szegedy": "Szegedy walk as written in thesis eqs. 6.6-6.8 (compile-only: its value is not the "
               "pixel's, docs/circuits.md)",
}


def require_walk_supported(model: WalkModel) -> None:
    """The coined walk needs a unitary coin for every material it meets."""
    if model.walk != "coined":
        return
    for name in model.coinless():
        mat = next(m for m in model.scene.materials if m.name == name)
        raise InputError(f"material '{name}' ({mat.kind}{', lobe cosine' if mat.lobe == 'cosine' else ''}) "
                         "has no unitary coin, so the coined walk cannot encode it; use `walk: history` "
                         "in the scene or `qrmc compile --walk history`",
                         file=model.scene.source, field=mat.where or "materials", line=mat.line)


def assemble_walk(model: WalkModel, pixel: Pixel, channel: int):
    if model.walk == "history":
        return assemble_history(model, pixel, channel)
    if model.walk == "szegedy":
        from .assemble_szegedy import assemble_szegedy

        return assemble_szegedy(model, pixel, channel)
    return assemble(model, pixel, channel)


def validation_oracle(model: WalkModel, pixel: Pixel):
    """An oracle whose reachability is the classical walk's support (szegedy: the history walk's)."""
    if model.walk == "coined":
        return assemble(model, pixel, 0)
    return assemble_history(model, pixel, 0)
