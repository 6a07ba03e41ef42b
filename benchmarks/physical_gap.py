"""How far qrmc's discretized light transport is from physical light transport, and which knob buys what.

For a scene and each bounce count B this compares the exact value of qrmc's walk with `steps: B` (the
exponential reference of the same discretization: the exact quantum value up to walk interference,
docs/accuracy.md) against the physical path tracer with B bounces (`qrmc reference --method pathtrace`:
continuous directions, exact traversal, unsnapped normals, cosine-weighted Lambertian).  Knobs:

* table: a built-in name, optionally `@SCALE+BITS`: the table's vectors scaled by SCALE (a shorter march
  step samples the ray more densely; `trace` still jumps to the surface in one walk step) with BITS more
  fraction bits than the table needs (finer shift directions), e.g. `circle:64@0.25+2`;
* shift: march | trace;
* lobe: uniform (the coined walk's Lambertian coin) | cosine (`lobe: cosine` on every lambertian
  material; history walk).  Both walks share one exponential reference for uniform lobes, so the walk
  knob is the lobe knob here.

A configuration the compile refuses (march: a walker leaves the grid or enters an interior voxel; trace
absorbs those walkers by its rule, walk/trace_walk.py, and refuses only open boundaries) is measured
again with the leaks absorbed (`exponential(leaks="absorb")`, as if the world outside were black) and
marked so: that value is what the walk would give, not what qrmc compiles today.  RMSE per channel over
the pixels both define.  A camera scene compares camera images (H x W x 3): qrmc's exact camera value
Le(x0) + Lr(x0) k E[f] of each first hit against `pathtrace_camera_image` (B bounces after x0).

    python benchmarks/physical_gap.py scenes/room2d.yaml --samples 8000 --json docs/data/physical_gap.json
    python benchmarks/physical_gap.py scenes/cornell3d.yaml --samples 1024 --bounces 2 3 4 --tables cube26 \
        --json docs/data/physical_gap_cornell3d.json
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import platform
import time

import numpy as np

from qrmc.compile.scene.loader import load_scene
from qrmc.compile.validate import check_walks
from qrmc.compile.walk.directions import DirectionTable, builtin_vectors, min_fraction_bits
from qrmc.compile.walk.walk_model import build_walk
from qrmc.errors import InputError
from qrmc.reference import reference_lightmap
from qrmc.reference.exponential import exponential_expectations, exponential_lightmap


def rmse(a, b):
    out = []
    for c in range(3):
        m = np.isfinite(a[..., c]) & np.isfinite(b[..., c])
        d = a[..., c][m] - b[..., c][m]
        out.append(float(np.sqrt(np.mean(d * d))))
    return out


def camera_values(model, leaks):
    """(H, W, 3) exact camera image of the walk (exponential), leaks "refuse" or "absorb"."""
    from qrmc.report.camera_render import hit_values
    from qrmc.run.camera_image import camera_image

    cmap = model.camera
    cam = {"hits": [{"cell": list(h.cell), "direction": h.direction} for h in cmap.hits],
           "samples": np.asarray(cmap.samples)}
    exp = exponential_expectations(model, leaks=leaks)
    return camera_image(cam, [], values=hit_values(model, cam, lambda i: exp[i]))


def exact_values(model, leaks):
    return camera_values(model, leaks) if model.camera is not None else exponential_lightmap(model, leaks=leaks)


def physical_values(model, samples, seed, bounces):
    if model.camera is not None:
        from qrmc.reference.pathtrace_camera import pathtrace_camera_image

        return pathtrace_camera_image(model, samples, seed, bounces=bounces, lobe="cosine")
    return reference_lightmap(model, "pathtrace", samples=samples, seed=seed, bounces=bounces, lobe="cosine")


def table_of(spec: str) -> DirectionTable:
    name, _, tail = spec.partition("@")
    _, vec = builtin_vectors(name)
    scale, extra = 1.0, 0
    if tail:
        s, _, b = tail.partition("+")
        scale, extra = float(s), int(b or 0)
    vec = vec * scale
    return DirectionTable(spec, vec, min(8, min_fraction_bits(vec) + extra))


def quadrature_floor(model, physical, counts=(16, 32, 64, 256)):
    """RMSE over the air pixels at one bounce of N exact rays (the circle:N directions, traced exactly from
    the cell centre, no lattice): the error of gathering over N point directions alone."""
    from qrmc.reference.pathtrace import PathScene, traverse

    sc = PathScene(model)
    out = {}
    for n in counts:
        _, vec = builtin_vectors(f"circle:{n}")
        diffs = []
        for px in model.pixels:
            if px.kind != "air":
                continue
            origin = np.tile(np.array(px.cell) + 0.5, (n, 1))
            hit, _, _, _ = traverse(sc.surface, origin, vec, np.tile(px.cell, (n, 1)))
            ok = hit[:, 0] >= 0
            value = np.zeros(3)
            if ok.any():
                value = sc.le[tuple(hit[ok].T)].sum(axis=0) / n
            diffs.append(value - physical[px.cell])
        out[n] = rmse(np.array(diffs)[None], np.zeros((1, len(diffs), 3)))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scene")
    ap.add_argument("--samples", type=int, default=8000)
    ap.add_argument("--bounces", type=int, nargs="+", default=[1, 3])
    ap.add_argument("--tables", nargs="+",
                    default=["compass8", "circle:16", "circle:32", "circle:64", "circle:64@0.25+2"])
    ap.add_argument("--shifts", nargs="+", default=["march", "trace"])
    ap.add_argument("--lobes", nargs="+", default=["uniform", "cosine"], help="the walk's Lambertian lobes")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json")
    args = ap.parse_args()
    t0 = time.time()
    base = load_scene(args.scene)
    rows, stderr = [], {}
    for b in args.bounces:
        scene_b = dataclasses.replace(base, steps=b)
        physical, err = physical_values(build_walk(scene_b), args.samples, args.seed, b)
        stderr[b] = float(np.nanmax(err))
        if b == 1 and base.dims == 2:
            floor = quadrature_floor(build_walk(scene_b), physical)
            print("exact-ray quadrature, air pixels, 1 bounce: "
                  + "; ".join(f"N={n}: {v[1]:.3f}" for n, v in floor.items()), flush=True)
        for spec in args.tables:
            for shift in args.shifts:
                for lobe in args.lobes:
                    mats = tuple(dataclasses.replace(m, lobe=lobe) if m.kind == "lambertian" else m
                                 for m in base.materials)
                    scene = dataclasses.replace(scene_b, shift=shift, materials=mats, directions=table_of(spec),
                                                walk="coined" if lobe == "uniform" else "history")
                    row = {"bounces": b, "table": spec, "shift": shift, "lobe": lobe, "walk": scene.walk,
                           "fraction_bits": scene.directions.fraction_bits}
                    try:
                        model = build_walk(scene)
                    except InputError as exc:
                        row["refused"] = str(exc)[:200]
                        rows.append(row)
                        print(f"B={b} {spec:>18} {shift:>5} {lobe:>7}: no walk ({str(exc)[:90]})")
                        continue
                    try:
                        if shift == "march":  # trace: the reference raises where the compile refuses
                            check_walks(model)
                        values, leaks = exact_values(model, "refuse"), "refuse"
                    except InputError as exc:
                        row["compile_refuses"] = str(exc)[:200]
                        values, leaks = exact_values(model, "absorb"), "absorb"
                    row["leaks"] = leaks
                    row["rmse"] = rmse(values, physical)
                    rows.append(row)
                    mark = " (leaks absorbed; compile refuses)" if leaks == "absorb" else ""
                    print(f"B={b} {spec:>18} {shift:>5} {lobe:>7}: "
                          + " / ".join(f"{x:.3f}" for x in row["rmse"]) + mark, flush=True)
    doc = {"scene": args.scene, "samples": args.samples, "seed": args.seed, "rows": rows,
           "quadrature_floor_air_1_bounce": floor if 1 in args.bounces and base.dims == 2 else None,
           "max_pathtrace_stderr": stderr, "seconds": time.time() - t0,
           "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "machine": platform.machine()}
    print(f"largest path-tracer standard error per bounce count: {stderr}; {doc['seconds']:.0f} s")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(doc, fh, indent=2)


if __name__ == "__main__":
    main()
