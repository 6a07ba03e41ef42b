"""An independent numpy statevector of the Szegedy walk as the thesis writes it (eqs. 6.6-6.8), without
qrmc's circuit code: the coin is C = 2 Phi Phi^T - I with the columns phi_a = |a> sum_b sqrt(P(a->b)) |b>
built explicitly over every (position, direction) pair a, the shift swaps the two copies."""

from __future__ import annotations

import math

import numpy as np

from .walk_numpy import Fields


def szegedy_state(model, pixel, channel, layout) -> np.ndarray:
    table, s = model.table, model.steps
    f = table.fraction_bits
    dims = model.scene.dims
    cur_names = list("xyz"[:dims]) + ["dir"]
    nxt_names = ["nx", "ny", "nz"][:dims] + ["ndir"]
    walker = [q for n in cur_names + nxt_names for q in layout[n].qubits]
    W = len(walker)
    assert walker == list(range(W)), "the walker registers are expected on the lowest qubits"
    F = Fields(layout)
    dim = 1 << table.bits
    d = table.count
    widths = [len(layout[n].qubits) for n in cur_names[:-1]]

    # Omega: every value of (position axes, direction) of one copy, as the walker index of that copy
    def split(idx, names):
        return [F.get(n)[idx] for n in names]

    one = 1 << sum(len(layout[n].qubits) for n in cur_names)
    # column phi_a as a vector over the walker index of both copies
    phi = np.zeros((1 << W, one))
    # enumerate a by building a basis index with only the current copy set
    for a in range(one):
        idx = np.array([0])
        rest = a
        vals = []
        for n in cur_names:
            width = len(layout[n].qubits)
            vals.append(rest & ((1 << width) - 1))
            rest >>= width
        for n, v in zip(cur_names, vals):
            idx = F.with_value(idx, n, v)
        pos, w = vals[:-1], vals[-1]
        vox = tuple(p >> f for p in pos)
        coin = int(model.coin_of[vox])
        if coin < 0 or w >= d:
            moves = {w: 1.0}
        else:
            p = np.asarray(model.transitions[coin])[:, w]
            moves = {o: p[o] for o in range(d) if p[o] > 0}
        for o, prob in moves.items():
            b = idx.copy()
            for k, n in enumerate(nxt_names[:-1]):
                step = table.shifts[o, k] if o < d else 0
                b = F.with_value(b, n, (pos[k] + step) % (1 << widths[k]))
            b = F.with_value(b, "ndir", o)
            phi[b[0], a] += math.sqrt(prob)

    psi = np.zeros(1 << layout.num_qubits)
    start = np.array([0])
    for n, v in zip(cur_names[:-1], model.start_position(pixel.cell)):
        start = F.with_value(start, n, v)
    dirs = range(d) if pixel.kind == "air" else [pixel.direction]
    for w in dirs:
        a_idx = F.with_value(start, "dir", w)[0]
        psi[: 1 << W] += phi[:, a_idx] / math.sqrt(len(dirs))  # R = phi_a0 (module docstring)
    psi = psi.astype(complex)

    def coin(psi):
        m = psi.reshape(-1, 1 << W)
        return (2 * (m @ phi) @ phi.T - m).reshape(-1)

    def swap(psi):
        dest = F.idx.copy()
        for c, n in zip(cur_names, nxt_names):
            dest = F.with_value(dest, n, F.get(c))
            dest = F.with_value(dest, c, F.get(n))
        out = np.zeros_like(psi)
        out[dest] = psi
        return out

    def ry_by_voxel(psi, reg, values):
        q = layout[reg].qubits[0]
        vox = tuple(F.get(n) >> f for n in cur_names[:-1])
        lv = np.clip(values[vox], 0, 1)
        c, sn = np.sqrt(1 - lv), np.sqrt(lv)
        bit = (F.idx >> q) & 1
        partner = F.idx ^ (1 << q)
        return np.where(bit == 0, c * psi - sn * psi[partner], sn * psi[partner] + c * psi)

    for i in range(1, s + 1):
        psi = swap(coin(psi))
        psi = ry_by_voxel(psi, f"le{i}", model.le[..., channel])
        if i < s:
            psi = ry_by_voxel(psi, f"lr{i}", model.lr[..., channel])
    out_q = layout["out"].qubits[0]
    if s > 1:
        new = np.zeros_like(psi)
        zero = F.get("step") == 0
        for k in range(s):
            new[F.with_value(F.idx[zero], "step", k)] += psi[zero] / math.sqrt(s)
        psi = new
    for i in range(1, s + 1):
        cond = (F.idx >> layout[f"le{i}"].qubits[0]) & 1 == 1
        for k in range(1, i):
            cond &= (F.idx >> layout[f"lr{k}"].qubits[0]) & 1 == 1
        if s > 1:
            cond &= F.get("step") == i - 1
        psi = np.where(cond, psi[F.idx ^ (1 << out_q)], psi)
    return psi
