"""Parse a YAML scene into the inert Scene; every problem names file, field and line."""

from __future__ import annotations

import os

import numpy as np

from qrmc.compile.walk.directions import (DirectionTable, DirectionTableError, builtin_vectors, min_fraction_bits,
                          resolution_problem, MAX_FRACTION_BITS)
from qrmc.errors import InputError
from .description import CHANNELS, MATERIAL_KINDS, Material, PixelSpec, Scene
from .yamlnode import Node, load_yaml_file
from .camera_spec import check_eye, parse_camera
from .primitives import inward_normals, paint_spheres, parse_spheres, sphere_normals

__all__ = ["load_scene", "MAX_STEPS", "EVALUATIONS"]

MAX_STEPS = 16
TOP_KEYS = {"name", "size", "steps", "directions", "fraction_bits", "materials", "legend", "fill",
            "layers", "boxes", "normals", "pixels", "spheres", "evaluation", "paths",
            "boundary_normals"}
EVALUATIONS = ("quantum", "emulated")
MATERIAL_KEYS = {"type", "reflectance", "emission"}


def load_scene(path: str | os.PathLike) -> Scene:
    path = str(path)
    root = load_yaml_file(path)
    top = root.mapping(TOP_KEYS, required={"size", "steps", "directions", "materials"})
    lines = {k: n.line for k, n in top.items()}

    name = top["name"].string() if "name" in top else os.path.splitext(os.path.basename(path))[0]
    if not name or not all(c.isalnum() or c in "-_" for c in name):
        raise (top.get("name") or root).error(f"expected a name of letters, digits, '-' or '_', got {name!r}")
    size = _size(top["size"])
    steps = top["steps"].integer(minimum=1)
    if steps > MAX_STEPS:
        raise top["steps"].error(f"expected at most {MAX_STEPS} steps, got {steps}")
    table = _directions(top["directions"], top.get("fraction_bits"), len(size), path)
    materials = _materials(top["materials"])
    index = {m.name: i for i, m in enumerate(materials)}
    grid = _grid(top, size, materials, index)
    spheres = parse_spheres(top.get("spheres"), size, lambda n: _material_ref(n, index))
    paint_spheres(grid, spheres)
    used = set(np.unique(grid).tolist())
    for i, m in enumerate(materials):
        if i not in used:
            raise top["materials"].mapping()[m.name].error(
                f"material '{m.name}' is defined but no voxel uses it (a typo?)")
    inward = {}
    if "boundary_normals" in top:
        mode = top["boundary_normals"].string()
        if mode not in ("derived", "inward"):
            raise top["boundary_normals"].error(f"expected 'derived' or 'inward', got {mode!r}")
        inward = inward_normals(grid, materials, table) if mode == "inward" else {}
    normals = {**inward, **sphere_normals(grid, spheres, materials, table),
               **_normals(top.get("normals"), size, grid, materials)}
    pixels = _pixels(top.get("pixels"), size)
    if pixels.camera is not None:
        check_eye(top["pixels"].mapping()["camera"], pixels.camera, grid, materials)
    evaluation = top["evaluation"].string() if "evaluation" in top else None
    if evaluation is not None and evaluation not in EVALUATIONS:
        raise top["evaluation"].error(f"expected one of {', '.join(EVALUATIONS)}, got {evaluation!r}")
    paths = top["paths"].integer(minimum=1) if "paths" in top else None
    return Scene(name=name, source=path, size=size, steps=steps, directions=table,
                 materials=materials, grid=grid, normal_overrides=normals, pixels=pixels, lines=lines,
                 evaluation=evaluation, paths=paths)


def _size(node: Node) -> tuple[int, ...]:
    items = node.items()
    if len(items) not in (2, 3):
        raise node.error(f"expected [X, Y] or [X, Y, Z], got {len(items)} values")
    size = []
    for item in items:
        n = item.integer(minimum=1)
        if n < 2 or n & (n - 1):
            raise item.error(f"each axis must be a power of two (2, 4, 8, ...), got {n}")
        size.append(n)
    return tuple(size)


def _directions(node: Node, fb_node: Node | None, dims: int, scene_path: str) -> DirectionTable:
    if node.is_scalar():
        name = node.string()
        try:
            tdims, vectors = builtin_vectors(name)
        except DirectionTableError as exc:
            raise node.error(str(exc)) from None
        if tdims != dims:
            raise node.error(f"table '{name}' is {tdims}D but the scene is {dims}D")
    else:
        spec = node.mapping({"file", "vectors", "step"})
        if ("file" in spec) == ("vectors" in spec):
            raise node.error("expected exactly one of 'file' or 'vectors'")
        if "file" in spec:
            rel = spec["file"].string()
            full = os.path.join(os.path.dirname(scene_path), rel)
            tnode = load_yaml_file(full)
            tnode = tnode.mapping({"vectors"}, required={"vectors"})["vectors"] if tnode.is_map() else tnode
            name, vec_node = rel, tnode
        else:
            name, vec_node = "inline", spec["vectors"]
        rows = [item.numbers(length=dims) for item in vec_node.items()]
        if len(rows) < 2:
            raise vec_node.error("expected at least 2 direction vectors")
        vectors = np.array(rows, float)
        if "step" in spec:
            step = spec["step"].number()
            if step <= 0:
                raise spec["step"].error(f"expected a positive step length, got {step}")
            vectors = vectors * step
        for j, item in enumerate(vec_node.items()):
            if not np.any(vectors[j]):
                raise item.error("a direction vector must not be zero")
        unit = vectors / np.linalg.norm(vectors, axis=1, keepdims=True)
        for a in range(len(unit)):
            for b in range(a):
                if np.allclose(unit[a], unit[b], atol=1e-12):
                    raise vec_node.items()[a].error(f"direction {a} repeats direction {b}")
    if fb_node is None or (fb_node.is_scalar() and fb_node.value() == "auto"):
        fb = min_fraction_bits(vectors)
        if fb is None:
            raise node.error(f"no position register with up to {MAX_FRACTION_BITS} fraction bits "
                             f"resolves this table: {resolution_problem(vectors, MAX_FRACTION_BITS)}")
    else:
        fb = fb_node.integer(minimum=0)
        if fb > MAX_FRACTION_BITS:
            raise fb_node.error(f"expected at most {MAX_FRACTION_BITS} fraction bits, got {fb}")
        problem = resolution_problem(vectors, fb)
        if problem is not None:
            need = min_fraction_bits(vectors)
            hint = f"; it needs fraction_bits: {need}" if need is not None else ""
            raise fb_node.error(f"a position register with {fb} fraction bits cannot resolve the "
                                f"direction table: {problem}{hint}")
    return DirectionTable(name=name, vectors=vectors, fraction_bits=fb)


def _rgb(node: Node, *, upper: float | None) -> tuple[float, float, float]:
    vals = [node.number()] * 3 if node.is_scalar() else node.numbers(length=3)
    for c, v in zip(CHANNELS, vals):
        if v < 0 or (upper is not None and v > upper):
            bound = f"in [0, {upper:g}]" if upper is not None else ">= 0"
            raise node.error(f"expected values {bound}, got {v:g} for channel {c}")
    return tuple(vals)


def _materials(node: Node) -> tuple[Material, ...]:
    out = []
    for name, mnode in node.mapping().items():
        spec = mnode.mapping(MATERIAL_KEYS, required={"type"})
        kind = spec["type"].string()
        if kind not in MATERIAL_KINDS:
            raise spec["type"].error(f"unknown material type '{kind}'; expected one of: "
                                     f"{', '.join(MATERIAL_KINDS)}")
        if kind != "air" and "reflectance" not in spec:
            raise mnode.error(f"a {kind} material needs 'reflectance'")
        refl = _rgb(spec["reflectance"], upper=1.0) if "reflectance" in spec else (1.0, 1.0, 1.0)
        emis = _rgb(spec["emission"], upper=None) if "emission" in spec else (0.0, 0.0, 0.0)
        out.append(Material(name=name, kind=kind, reflectance=refl, emission=emis))
    if not out:
        raise node.error("expected at least one material")
    return tuple(out)


def _material_ref(node: Node, index: dict[str, int]) -> int:
    name = node.string()
    if name not in index:
        raise node.error(f"unknown material '{name}'; defined: {', '.join(index)}")
    return index[name]


def _grid(top: dict[str, Node], size, materials, index) -> np.ndarray:
    if "layers" not in top and "fill" not in top:
        raise top["materials"].error("the scene needs 'layers' or 'fill' to say which voxel holds what")
    if "layers" in top and "fill" in top:
        raise top["fill"].error("layers already give every voxel; use 'fill' only without 'layers'")
    grid = np.full(size, -1, dtype=np.int64)
    if "fill" in top:
        grid[...] = _material_ref(top["fill"], index)
    if "layers" in top:
        if "legend" not in top:
            raise top["layers"].error("layers need a 'legend' mapping characters to materials")
        legend = {}
        for ch, mnode in top["legend"].mapping().items():
            if len(ch) != 1 or ch.isspace():
                raise mnode.error(f"legend keys must be single visible characters, got {ch!r}")
            legend[ch] = _material_ref(mnode, index)
        layers = top["layers"].items()
        seen: set[str] = set()
        depth = size[2] if len(size) == 3 else 1
        if len(layers) != depth:
            raise top["layers"].error(f"expected {depth} layer(s) (one per z), got {len(layers)}")
        for z, layer in enumerate(layers):
            rows = layer.string().strip("\n").split("\n")
            rows = [r.strip() for r in rows]
            if len(rows) != size[1]:
                raise layer.error(f"expected {size[1]} rows (size y), got {len(rows)}")
            block = 1 if layer.raw.style in ("|", ">") else 0
            for y, row in enumerate(rows):
                if len(row) != size[0]:
                    raise InputError(f"row {y} has {len(row)} characters, expected {size[0]} (size x)",
                                     file=layer.file, field=layer.path, line=layer.line + block + y)
                for x, ch in enumerate(row):
                    if ch not in legend:
                        raise InputError(f"character {ch!r} at x={x}, y={y} is not in the legend",
                                         file=layer.file, field=layer.path, line=layer.line + block + y)
                    grid[(x, y, z)[:len(size)]] = legend[ch]
                    seen.add(ch)
        for ch, mnode in top["legend"].mapping().items():
            if ch not in seen:
                raise mnode.error(f"legend character {ch!r} is not used in any layer (a typo?)")
    elif "legend" in top:
        raise top["legend"].error("a legend is only used with 'layers'")
    for bnode in top["boxes"].items() if "boxes" in top else []:
        box = bnode.mapping({"material", "min", "max"}, required={"material", "min", "max"})
        lo = [n.integer() for n in box["min"].items()]
        hi = [n.integer() for n in box["max"].items()]
        for key, corner in (("min", lo), ("max", hi)):
            if len(corner) != len(size) or any(not 0 <= c < s for c, s in zip(corner, size)):
                raise box[key].error(f"expected {len(size)} voxel coordinates inside size {list(size)}")
        if any(a > b for a, b in zip(lo, hi)):
            raise bnode.error("expected min <= max on every axis")
        grid[tuple(slice(a, b + 1) for a, b in zip(lo, hi))] = _material_ref(box["material"], index)
    return grid


def _cell(node: Node, size) -> tuple[int, ...]:
    coords = [n.integer() for n in node.items()]
    if len(coords) != len(size) or any(not 0 <= c < s for c, s in zip(coords, size)):
        raise node.error(f"expected {len(size)} voxel coordinates inside size {list(size)}, got {coords}")
    return tuple(coords)


def _normals(node: Node | None, size, grid, materials) -> dict:
    out = {}
    for item in node.items() if node is not None else []:
        spec = item.mapping({"at", "normal"}, required={"at", "normal"})
        cell = _cell(spec["at"], size)
        if not materials[int(grid[cell])].is_surface:
            raise spec["at"].error(f"voxel {list(cell)} is air; only surfaces take a normal")
        vec = spec["normal"].numbers(length=len(size))
        if not any(vec):
            raise spec["normal"].error("a normal must not be zero")
        out[cell] = tuple(vec)
    return out


def _pixels(node: Node | None, size) -> PixelSpec:
    if node is None:
        return PixelSpec("lightmap")
    if node.is_scalar():
        if node.value() != "lightmap":
            raise node.error(f"expected 'lightmap' or a mapping {{cells: [...]}}, got {node.value()!r}")
        return PixelSpec("lightmap")
    spec = node.mapping({"cells", "camera"})
    if "camera" in spec:
        if "cells" in spec:
            raise node.error("expected one of 'cells' or 'camera'")
        return PixelSpec("camera", camera=parse_camera(spec["camera"], size))
    if "cells" not in spec:
        raise node.error("expected 'cells'")
    cells = tuple(_cell(c, size) for c in spec["cells"].items())
    if not cells:
        raise spec["cells"].error("expected at least one cell")
    return PixelSpec("cells", cells)
