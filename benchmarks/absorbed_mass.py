"""How much of the walk `shift: trace`'s absorbing rule removes: with Le = Lr = 1 everywhere the value of a
pixel is sum_i Pr(walker alive after step i), so 1 - value / s is the absorbed share of the walk (averaged
over steps), per pixel; printed as the mean and the largest over the pixels (exponential reference).

    python benchmarks/absorbed_mass.py scenes/room2d.yaml --steps 3 --tables compass8 circle:16 circle:32 circle:64
    python benchmarks/absorbed_mass.py scenes/cornell3d.yaml --steps 2 3 4 --tables cube26
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

from qrmc.compile.scene.loader import load_scene
from qrmc.compile.walk.walk_model import build_walk
from qrmc.reference.exponential import exponential_expectations
from physical_gap import table_of


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scene")
    ap.add_argument("--steps", type=int, nargs="+", default=[3])
    ap.add_argument("--tables", nargs="+", default=["compass8"])
    args = ap.parse_args()
    base = load_scene(args.scene)
    for s in args.steps:
        for spec in args.tables:
            model = build_walk(dataclasses.replace(base, steps=s, shift="trace", directions=table_of(spec)))
            ones = np.ones_like(model.le)
            furnace = dataclasses.replace(model, le=ones, lr=ones)
            alive = exponential_expectations(furnace)[:, 0] / s
            lost = 1 - alive
            print(f"s={s} {spec:>18}: absorbed share mean {lost.mean():.4f}, largest {lost.max():.4f} "
                  f"({len(lost)} pixels)", flush=True)


if __name__ == "__main__":
    main()
