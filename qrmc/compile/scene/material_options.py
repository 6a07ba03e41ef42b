"""The per-type keys of a material (lambertian lobe, glossy exponent, tabulated matrix), checked with lines."""

from __future__ import annotations

import os

import numpy as np

from .yamlnode import Node, load_yaml_file

__all__ = ["OPTION_KEYS", "material_options", "LOBES"]

OPTION_KEYS = {"lambertian": {"lobe"}, "glossy": {"exponent"}, "tabulated": {"matrix"}}
LOBES = ("uniform", "cosine")
MAX_EXPONENT = 1e4
TOL = 1e-9


def material_options(kind: str, spec: dict[str, Node], mnode: Node, d: int, scene_path: str) -> dict:
    """Keyword fields of Material for this type; an option of another type is refused by name."""
    for key in set().union(*OPTION_KEYS.values()):
        if key in spec and key not in OPTION_KEYS.get(kind, ()):
            owner = next(k for k, v in OPTION_KEYS.items() if key in v)
            raise spec[key].error(f"'{key}' is an option of {owner} materials, not of {kind}")
    out = {"where": mnode.path, "line": mnode.line}
    if kind == "lambertian" and "lobe" in spec:
        lobe = spec["lobe"].string()
        if lobe not in LOBES:
            raise spec["lobe"].error(f"expected lobe {' or '.join(LOBES)}, got {lobe!r}")
        out["lobe"] = lobe
    if kind == "glossy":
        if "exponent" not in spec:
            raise mnode.error("a glossy material needs 'exponent' (the Phong exponent, e.g. 20)")
        e = spec["exponent"].number()
        if not 0 <= e <= MAX_EXPONENT:
            raise spec["exponent"].error(f"expected an exponent in [0, {MAX_EXPONENT:g}], got {e:g}")
        out["exponent"] = e
    if kind == "tabulated":
        if "matrix" not in spec:
            raise mnode.error("a tabulated material needs 'matrix': one row per incoming direction, "
                              "entry o = p(o | i), inline or {file: brdf.yaml}")
        out["matrix"] = _matrix(spec["matrix"], d, scene_path)
    return out


def _matrix(node: Node, d: int, scene_path: str) -> tuple:
    """Rows i (incoming), entries o: p(o|i) >= 0, each row <= 1.  Stored transposed: P[o][i]."""
    if node.is_map():
        ref = node.mapping({"file"}, required={"file"})["file"]
        full = os.path.join(os.path.dirname(scene_path), ref.string())
        loaded = load_yaml_file(full)
        node = loaded.mapping({"matrix"}, required={"matrix"})["matrix"] if loaded.is_map() else loaded
    rows = node.items()
    if len(rows) != d:
        raise node.error(f"expected {d} rows (one per direction of the table), got {len(rows)}")
    out = np.zeros((d, d))
    for i, row in enumerate(rows):
        vals = row.numbers()
        if len(vals) != d:
            raise row.error(f"row {i} has {len(vals)} entries, expected {d} (one per outgoing direction)")
        for o, v in enumerate(vals):
            if v < 0:
                raise row.error(f"row {i} entry {o}: a probability must be >= 0, got {v:g}")
        total = sum(vals)
        if total > 1 + TOL:
            raise row.error(f"row {i} sums to {total:.6g} > 1: a surface cannot reflect more energy than "
                            "arrives (the deficit below 1 is absorption)")
        out[:, i] = vals
    return tuple(tuple(float(v) for v in r) for r in out)
