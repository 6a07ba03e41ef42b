"""Whole-scene checks that need the walk: no walker leaves the grid or enters an interior voxel."""

from __future__ import annotations


from qrmc.compile.circuit.ir import Coin, Shift
from qrmc.compile.circuit.assemble import AXES, assemble
from qrmc.errors import InputError
from qrmc.compile.passes.reach import reachability, value_of
from qrmc.compile.walk.walk_model import WalkModel

__all__ = ["check_walks"]


def check_walks(model: WalkModel) -> None:
    scene = model.scene
    f = model.table.fraction_bits
    for pixel in model.pixels:
        oracle = assemble(model, pixel, 0)
        reach = reachability(oracle)
        axes = [oracle.layout[AXES[a]].qubits for a in range(scene.dims)]
        dirq = oracle.layout["dir"].qubits
        if reach.leaks:
            index, state, _ = reach.leaks[0]
            op = oracle.ops[index]
            assert isinstance(op, Shift)
            cell = [value_of(state, ax) >> f for ax in axes]
            w = value_of(state, dirq)
            vec = tuple(float(v) for v in model.table.vectors[w])
            raise InputError(
                f"open boundary: a walker from pixel {list(pixel.cell)} at voxel {cell} moving {vec} "
                f"leaves the grid at step {op.step}; close the boundary with surface voxels",
                file=scene.source, field="layers", line=scene.lines.get("layers"))
        # a walker needs a normal only where a coin acts on it: before each coin (after R has prepared
        # it; between R's X gates the position is half-set), not at the last position, which is only sampled
        for op, states in zip(oracle.ops, reach.before):
            if not isinstance(op, Coin):
                continue
            for state in states:
                cell = tuple(value_of(state, ax) >> f for ax in axes)
                if scene.material_at(cell).is_surface and model.coin_of[cell] < 0:
                    raise InputError(
                        f"a walker from pixel {list(pixel.cell)} reaches voxel {list(cell)}, a surface "
                        "with no air neighbour, so no normal; give it one under 'normals'",
                        file=scene.source, field="layers", line=scene.lines.get("layers"))
