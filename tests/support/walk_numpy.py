"""An independent numpy statevector of the contract in docs/circuits.md, written without any of qrmc's
circuit code: dense index arithmetic over the documented register layout."""

from __future__ import annotations

import math

import numpy as np


class Fields:
    def __init__(self, layout):
        self.layout = layout
        self.n = layout.num_qubits
        self.idx = np.arange(1 << self.n, dtype=np.int64)

    def get(self, name):
        qs = self.layout[name].qubits
        val = np.zeros_like(self.idx)
        for b, q in enumerate(qs):
            val |= ((self.idx >> q) & 1) << b
        return val

    def with_value(self, idx, name, value):
        out = idx.copy()
        for b, q in enumerate(self.layout[name].qubits):
            out &= ~(1 << q)
            out |= ((value >> b) & 1) << q
        return out


def trace_target(model, pos, w):
    """The trace step, written out point by point (docs/circuits.md): keep adding the displacement until
    the walker leaves the grid or stands in a surface voxel that it entered from air, or whose snapped
    normal does not point along w (interior voxels, with no normal, stop it too)."""
    scene, table = model.scene, model.table
    f = table.fraction_bits
    pos = list(pos)
    air = lambda v: scene.materials[scene.grid[v]].kind == "air"  # noqa: E731
    while True:
        prev = tuple(p >> f for p in pos)
        pos = [p + int(table.shifts[w, a]) for a, p in enumerate(pos)]
        vox = tuple(p >> f for p in pos)
        if any(not 0 <= v < n for v, n in zip(vox, scene.size)):
            return pos
        if air(vox):
            continue
        n = model.normals.get(vox)
        if air(prev) or n is None or float(np.dot(table.unit[w], table.unit[n])) <= 1e-9:
            return pos


def trace_fate(model, pos, w):
    """(target, lattice steps taken, fate) of one traced jump, point by point: 'wall' if it leaves the grid
    without standing in air on the way (its start included), 'open' if it leaves after air, 'interior'
    if it stops in a surface voxel with no normal, else 'live' (docs/circuits.md, the absorbing rule)."""
    scene, table = model.scene, model.table
    f = table.fraction_bits
    air = lambda v: scene.materials[scene.grid[v]].kind == "air"  # noqa: E731
    seen_air = air(tuple(p >> f for p in pos))
    target, n = list(pos), 0
    while True:
        prev = tuple(p >> f for p in target)
        target = [p + int(table.shifts[w, a]) for a, p in enumerate(target)]
        n += 1
        vox = tuple(p >> f for p in target)
        if any(not 0 <= v < k for v, k in zip(vox, scene.size)):
            return target, n, "open" if seen_air else "wall"
        if air(vox):
            seen_air = True
            continue
        normal = model.normals.get(vox)
        if normal is None:
            return target, n, "interior"
        if air(prev) or float(np.dot(table.unit[w], table.unit[normal])) <= 1e-9:
            return target, n, "live"


def trace_fates(model, pixel, floor=1e-24):
    """Per step i = 1..s: {(p, w): (target, fate)} over the classical support (every state a branch with
    p(w'|w) > floor per step reaches), collisions resolved: of the live walkers of one direction that
    land on one state, the one fewest lattice steps away is kept, the others are 'collision'."""
    f = model.table.fraction_bits
    start = tuple(model.start_position(pixel.cell))
    states = {(start, w) for w in (range(model.table.count) if pixel.kind == "air" else [pixel.direction])}
    out = []
    for _ in range(model.steps):
        after = set()
        for p, w in states:
            c = int(model.coin_of[tuple(v >> f for v in p)])
            if c < 0:
                after.add((p, w))
            else:
                col = np.asarray(model.transitions[c])[:, w]
                after |= {(p, int(o)) for o in range(len(col)) if col[o] > floor}
        fates, best = {}, {}
        for p, w in sorted(after):
            target, n, fate = trace_fate(model, list(p), w)
            fates[(p, w)] = [tuple(target), n, fate]
            if fate == "live":
                key = (tuple(target), w)
                best[key] = min(best.get(key, n), n)
        for (p, w), rec in fates.items():
            if rec[2] == "live" and rec[1] > best[(rec[0], w)]:
                rec[2] = "collision"
        out.append({k: (v[0], v[2]) for k, v in fates.items()})
        states = {(t, w) for (p, w), (t, fate) in out[-1].items() if fate == "live"}
    return out


def reference_state(model, pixel, channel, layout) -> np.ndarray:
    scene, table, s = model.scene, model.table, model.steps
    f = table.fraction_bits
    axes = "xyz"[:scene.dims]
    nq = layout.num_qubits
    traced = getattr(scene, "shift", "march") == "trace"
    fates = trace_fates(model, pixel) if traced else None
    # one extra top qubit marks absorbed walkers: nothing acts on them but the P block
    F = Fields(layout)
    F.idx = np.arange(2 << nq, dtype=np.int64)
    dead = F.idx >> nq & 1 == 1
    psi = np.zeros(2 << nq, complex)
    start = model.start_position(pixel.cell)
    base = 0
    for a, v in zip(axes, start):
        base = F.with_value(np.array([base]), a, v)[0]
    if pixel.kind == "air":
        for w in range(table.count):
            psi[F.with_value(np.array([base]), "dir", w)[0]] = 1 / math.sqrt(table.count)
    else:
        psi[F.with_value(np.array([base]), "dir", pixel.direction)[0]] = 1
    dim = 1 << table.bits
    coins = []
    for mat in model.coins:
        full = np.eye(dim, dtype=complex)
        full[:len(mat), :len(mat)] = mat
        coins.append(full)

    def voxel_fields():
        return tuple(F.get(a) >> f for a in axes)

    def apply_coin(psi):
        vox = voxel_fields()
        cid = model.coin_of[vox]
        w = F.get("dir")
        out = np.zeros_like(psi)
        ident = (cid < 0) | dead
        out[ident] += psi[ident]
        cid = np.where(dead, -1, cid)
        for c, mat in enumerate(coins):
            sel = cid == c
            for w_in in range(dim):
                src = sel & (w == w_in)
                if not src.any():
                    continue
                for w_out in range(dim):
                    amp = mat[w_out, w_in]
                    if amp != 0:
                        out[F.with_value(F.idx[src], "dir", w_out)] += amp * psi[src]
        return out

    def march_to_surface(pos, w):
        return trace_target(model, pos, w)

    def apply_trace(psi, step):
        w = F.get("dir")
        coords = [F.get(a) for a in axes]
        out = np.zeros_like(psi)
        seen = set()
        for i in np.flatnonzero(np.abs(psi) > 0):
            pos = [int(c[i]) for c in coords]
            if dead[i]:
                out[i] += psi[i]
                continue
            new = march_to_surface(pos, int(w[i]))
            target, fate = fates[step - 1][(tuple(pos), int(w[i]))]
            assert list(target) == list(new)
            if fate != "live":
                out[i | 1 << nq] += psi[i]
                continue
            j = int(i)
            for a, v in zip(axes, new):
                for b, q in enumerate(layout[a].qubits):
                    j = (j & ~(1 << q)) | (((v % (1 << len(layout[a].qubits))) >> b & 1) << q)
            assert j not in seen, "the trace step must be injective on the support"
            seen.add(j)
            out[j] += psi[i]
        return out

    def apply_shift(psi, step):
        if traced:
            return apply_trace(psi, step)
        w = F.get("dir")
        dest = F.idx.copy()
        for a_i, a in enumerate(axes):
            width = len(layout[a].qubits)
            sh = np.array([table.shifts[k, a_i] if k < table.count else 0 for k in range(dim)])
            dest = F.with_value(dest, a, (F.get(a) + sh[w]) % (1 << width))
        out = np.zeros_like(psi)
        out[dest] = psi
        return out

    def apply_ry_by_voxel(psi, reg, values):
        q = layout[reg].qubits[0]
        vox = voxel_fields()
        lv = np.clip(values[vox], 0, 1)
        c, sn = np.sqrt(1 - lv), np.sqrt(lv)  # RY(2 asin sqrt L)|0> = sqrt(1-L)|0> + sqrt(L)|1>
        bit = (F.idx >> q) & 1
        partner = F.idx ^ (1 << q)
        out = np.where(bit == 0, c * psi - sn * psi[partner], sn * psi[partner] + c * psi)
        return np.where(dead, psi, out)

    for i in range(1, s + 1):
        psi = apply_coin(psi)
        psi = apply_shift(psi, i)
        psi = apply_ry_by_voxel(psi, f"le{i}", model.le[..., channel])
        if i < s:
            psi = apply_ry_by_voxel(psi, f"lr{i}", model.lr[..., channel])
    out_q = layout["out"].qubits[0]
    if s > 1:
        stepq = layout["step"].qubits
        new = np.zeros_like(psi)
        zero_step = F.get("step") == 0
        for k in range(s):
            new[F.with_value(F.idx[zero_step], "step", k)] += psi[zero_step] / math.sqrt(s)
        psi = new
    for i in range(1, s + 1):
        cond = (F.idx >> layout[f"le{i}"].qubits[0]) & 1 == 1
        for k in range(1, i):
            cond &= (F.idx >> layout[f"lr{k}"].qubits[0]) & 1 == 1
        if s > 1:
            cond &= F.get("step") == i - 1
        psi = np.where(cond, psi[F.idx ^ (1 << out_q)], psi)
    # without absorbed walkers the state is the circuit's; with them, compare sample-qubit marginals
    return psi[:1 << nq] if not np.any(psi[1 << nq:]) else psi


def probability_one(psi, qubit) -> float:
    idx = np.arange(len(psi))
    return float(np.sum(np.abs(psi[(idx >> qubit) & 1 == 1]) ** 2))
