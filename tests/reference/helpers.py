"""Shared pieces of the reference tests: scenes written to tmp_path and a plain branch enumeration."""

from __future__ import annotations

import itertools
import textwrap
from pathlib import Path

import numpy as np

from qrmc.compile.scene.loader import load_scene
from qrmc.compile.walk.walk_model import build_walk

SCENES = Path(__file__).resolve().parents[2] / "scenes"


def scene_model(tmp_path, text: str, name: str = "hand"):
    path = tmp_path / f"{name}.yaml"
    path.write_text(textwrap.dedent(text))
    return build_walk(load_scene(path))


def shipped_model(name: str):
    return build_walk(load_scene(SCENES / f"{name}.yaml"))


def pixel_at(model, cell):
    (px,) = [p for p in model.pixels if p.cell == tuple(cell)]
    return px


def brute_force(model, pixel) -> np.ndarray:
    """emission_scale * E[f] for the three channels, by listing every branch of the walk one by one.

    A branch is (w0, w1, ..., ws): w0 from the pixel's start distribution, wi the direction chosen by
    the coin at step i.  Its probability is q(w0) * prod |C[wi, w(i-1)]|^2.
    """
    table = model.table
    d, s, f = table.count, model.steps, table.fraction_bits
    shifts = table.shifts
    size = model.scene.size
    if pixel.kind == "air":
        starts = [(w, 1.0 / d) for w in range(d)]
    else:
        starts = [(pixel.direction, 1.0)]
    total = np.zeros(3)
    for w0, q in starts:
        for choice in itertools.product(range(d), repeat=s):
            prob = q
            pos = list(model.start_position(pixel.cell))
            w = w0
            through = np.ones(3)
            value = np.zeros(3)
            for i, w_new in enumerate(choice, start=1):
                vox = tuple(p >> f for p in pos)
                k = model.coin_of[vox]
                amp = model.coins[k][w_new, w] if k >= 0 else (1.0 if w_new == w else 0.0)
                prob *= abs(amp) ** 2
                if prob == 0.0:
                    break
                pos = [p + int(sh) for p, sh in zip(pos, shifts[w_new])]
                vox = tuple(p >> f for p in pos)
                assert all(0 <= v < n for v, n in zip(vox, size)), "branch left the grid"
                value = value + through * model.le[vox]
                if i < s:
                    through = through * model.lr[vox]
                w = w_new
            else:
                total += prob * value
    return model.emission_scale * total
