"""Side-by-side images of one scene: qrmc's exact map with `march` and with `trace` (exponential reference of
each shift, the value the oracles estimate) and the physical path tracer with the same bounces.

A light map is drawn as values[x, y] with y down (row 0 at the top), a camera scene as its H x W image;
every panel uses the render's tone map (linear, clipped at 1).  A shift the compile refuses is drawn with
its leaking walkers absorbed and says so in its title.  With --render DIR (a `qrmc render --shift trace`
folder) the trace panel is that render's quantum estimate instead.

    python benchmarks/trace_images.py scenes/room2d.yaml --render renders/room2d-trace --out docs/img/room2d_shifts.png
    python benchmarks/trace_images.py scenes/cornell3d.yaml --samples 512 --out docs/img/cornell3d_shifts.png
    python benchmarks/trace_images.py scenes/room2d.yaml --trace-table circle:32 --trace-lobe cosine --out docs/img/room2d_shifts_circle32.png
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import time

import numpy as np

from qrmc.compile.scene.loader import load_scene
from qrmc.compile.validate import check_walks
from qrmc.compile.walk.walk_model import build_walk
from qrmc.errors import InputError
from qrmc.report.images import tone_map
from physical_gap import exact_values, physical_values, rmse, table_of


def panel(values, is_camera):
    img = values if is_camera else np.transpose(values, (1, 0, 2))
    return tone_map(img, 1.0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scene")
    ap.add_argument("--samples", type=int, default=4000, help="physical paths per pixel")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--render", help="a `qrmc render --shift trace` folder: its estimate is the trace panel")
    ap.add_argument("--out", required=True)
    ap.add_argument("--trace-table", help="the trace panel's direction table (physical_gap.py's table specs), "
                    "e.g. circle:32; default: the scene's")
    ap.add_argument("--trace-lobe", choices=["uniform", "cosine"], default="uniform",
                    help="the trace panel's Lambertian lobe (cosine: the history walk)")
    args = ap.parse_args()
    t0 = time.time()
    base = load_scene(args.scene)
    maps, titles, notes = [], [], {}
    for shift in ("march", "trace"):
        scene = dataclasses.replace(base, shift=shift)
        if shift == "trace" and (args.trace_table or args.trace_lobe == "cosine"):
            mats = tuple(dataclasses.replace(m, lobe=args.trace_lobe) if m.kind == "lambertian" else m
                         for m in base.materials)
            scene = dataclasses.replace(scene, materials=mats,
                                        walk="history" if args.trace_lobe == "cosine" else scene.walk,
                                        directions=table_of(args.trace_table) if args.trace_table else base.directions)
        model = build_walk(scene)
        try:
            check_walks(model)
            values, note = exact_values(model, "refuse"), ""
        except InputError:
            values, note = exact_values(model, "absorb"), ", leaks absorbed (compile refuses)"
        if shift == "trace" and args.render:
            name = "image.npy" if model.camera is not None else "lightmap.npy"
            values, note = np.load(os.path.join(args.render, "run", name)), ", quantum estimate"
        maps.append(values)
        custom = shift == "trace" and (args.trace_table or args.trace_lobe == "cosine")
        extra = f", {model.table.name}, {args.trace_lobe} lobe" if custom else ""
        titles.append(f"{shift}, s = {base.steps}{extra}{note}")
        notes[shift] = note
    physical, err = physical_values(build_walk(base), args.samples, args.seed, base.steps)
    maps.append(physical)
    titles.append(f"physical, {base.steps} bounces")
    camera = base.pixels.kind == "camera"

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 4), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    for ax, values, title in zip(fig.subplots(1, 3), maps, titles):
        ax.imshow(panel(values, camera), interpolation="nearest")
        ax.set_title(title, fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.savefig(args.out, format="png")
    doc = {"scene": args.scene, "out": args.out, "samples": args.samples, "seed": args.seed,
           "render": args.render, "trace_table": args.trace_table, "trace_lobe": args.trace_lobe, "titles": titles,
           "rmse_vs_physical": {s: rmse(m, physical) for s, m in zip(("march", "trace"), maps)},
           "max_physical_stderr": float(np.nanmax(err)), "seconds": time.time() - t0,
           "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "machine": platform.machine()}
    print(json.dumps(doc, indent=1))


if __name__ == "__main__":
    main()
