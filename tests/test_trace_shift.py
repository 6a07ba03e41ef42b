"""shift: trace — one walk step per bounce: the synthesised transpositions, whole oracles against an
independent numpy statevector that marches each basis state to its surface, and against the exponential
reference of the same bounces."""

import dataclasses

import numpy as np
import pytest
from click.testing import CliRunner
from qiskit import QuantumCircuit
from qiskit.quantum_info import Operator

from conftest import scene_path
from qrmc.cli import cli
from qrmc.compile.circuit.assemble import assemble
from qrmc.compile.circuit.ir import TraceShift
from qrmc.compile.circuit.lower import lower
from qrmc.compile.circuit.trace_shift import _synthesize, lower_trace_shift, position_value
from qrmc.compile.passes import optimize
from qrmc.compile.passes.reach import _trace
from qrmc.compile.scene.loader import load_scene
from qrmc.compile.walk.walk_model import build_walk
from qrmc.reference.exponential import exponential_lightmap, exponential_probability
from support.sim import statevector
from support.walk_numpy import probability_one, reference_state

EXACT = 1e-12


def model(name, shift="trace"):
    return build_walk(dataclasses.replace(load_scene(scene_path(name)), shift=shift))


@pytest.mark.parametrize("seed", range(6))
def test_transpositions_realise_a_random_partial_injection(seed):
    rng = np.random.default_rng(seed)
    widths, dir_bits = [3, 2], 2
    npos = sum(widths)
    pos_qubits, dirq = tuple(range(npos)), tuple(range(npos, npos + dir_bits))
    support = set()
    moves = {}
    for w in range(1 << dir_bits):
        src = rng.choice(1 << npos, size=rng.integers(1, 9), replace=False)
        dst = rng.choice(1 << npos, size=len(src), replace=False)
        for a, b in zip(src, dst):
            pa = (int(a) & 7, int(a) >> 3)
            pb = (int(b) & 7, int(b) >> 3)
            support.add((pa, w))
            moves[(pa, w)] = (pb, w)
    swaps = _synthesize(frozenset(support), moves, widths, dir_bits, pos_qubits, dirq)
    op = TraceShift(1, pos_qubits, dirq, swaps)
    qc = QuantumCircuit(npos + dir_bits)
    lower_trace_shift(qc, op)
    unitary = Operator(qc).data  # column j: the image of basis state j
    for (p, w), (q, _) in moves.items():
        index = p[0] | p[1] << 3 | w << npos
        want = q[0] | q[1] << 3 | w << npos
        assert _trace(op, index) == want  # the reachability pass simulates the gates exactly
        assert abs(abs(unitary[want, index]) - 1) < EXACT


@pytest.mark.parametrize("name", ["tiny2d", "mirror2d"])
def test_trace_oracles_match_the_numpy_model(name):
    m = model(name)
    for i, pixel in enumerate(m.pixels[::2]):
        ch = i % 3
        o = assemble(m, pixel, ch)
        ref = reference_state(m, pixel, ch, o.layout)
        assert np.max(np.abs(statevector(lower(o)) - ref)) < EXACT, pixel.cell
        opt = optimize(o)
        p = probability_one(statevector(lower(opt)), opt.objective) if opt.ops else 0.0
        assert abs(p - probability_one(ref, o.objective)) < EXACT, pixel.cell


def test_trace_on_tiny2d_equals_the_exponential_reference_of_the_same_bounces():
    m = model("tiny2d")
    for pixel in m.pixels:
        for ch in range(3):
            opt = optimize(assemble(m, pixel, ch))
            p = probability_one(statevector(lower(opt)), opt.objective) if opt.ops else 0.0
            assert abs(p - exponential_probability(m, pixel, ch)) < EXACT, (pixel.cell, ch)


def test_room2d_trace_reaches_light_more_than_three_voxels_away():
    march, trace = model("room2d", "march"), model("room2d", "trace")
    vm, vt = exponential_lightmap(march), exponential_lightmap(trace)
    # a pixel that three voxel steps leave dark but three bounces light
    dark = [(p, c) for p in trace.pixels for c in range(3) if vm[p.cell][c] == 0 and vt[p.cell][c] > 0.05]
    assert dark
    pixel, ch = dark[0]
    opt = optimize(assemble(trace, pixel, ch))
    p = probability_one(statevector(lower(opt)), opt.objective)
    assert abs(p * trace.steps * trace.emission_scale - vt[pixel.cell][ch]) < 1e-9
    assert optimize(assemble(march, pixel, ch)).facts.trivially_zero


def test_bad_shift_input(scene_file, tmp_path):
    text = open(scene_path("tiny2d")).read()
    runner = CliRunner()
    bad = scene_file(text.replace("steps: 2", "steps: 2\nshift: bounce"), "bad.yaml")
    res = runner.invoke(cli, ["compile", bad, "-o", str(tmp_path / "o1"), "--quiet"])
    assert res.exit_code == 2 and "shift" in res.output and "bounce" in res.output
    open_room = text.replace("cgLc\n    g..r", "cgLc\n    ...r")  # a hole in the left wall
    hole = scene_file(open_room.replace("steps: 2", "steps: 2\nshift: trace"), "hole.yaml")
    res = runner.invoke(cli, ["compile", hole, "-o", str(tmp_path / "o2"), "--quiet"])
    assert res.exit_code == 2 and "shift: open boundary" in res.output and "crosses air and leaves the grid" in res.output
    assert not (tmp_path / "o2").exists()
    res = runner.invoke(cli, ["reference", hole, "-o", str(tmp_path / "h.npy")])  # absorbing is not offered
    assert res.exit_code == 2 and "shift: open boundary" in res.output and not (tmp_path / "h.npy").exists()
    fog = scene_file(text.replace("air:    {type: air}", "air:    {type: air, reflectance: 0.9}"), "fog.yaml")
    res = runner.invoke(cli, ["compile", fog, "--shift", "trace", "-o", str(tmp_path / "o3"), "--quiet"])
    assert res.exit_code == 2 and "absorbing air" in res.output


def fine_tiny2d(walk="coined", table="circle:24"):
    from qrmc.compile.walk.directions import DirectionTable, builtin_vectors, min_fraction_bits

    _, vec = builtin_vectors(table)
    scene = dataclasses.replace(load_scene(scene_path("tiny2d")), shift="trace", walk=walk,
                                directions=DirectionTable(table, vec, min_fraction_bits(vec)))
    return build_walk(scene)


def test_trace_passes_surfaces_met_from_behind_as_the_written_out_rule_says():
    # random walker states in surface voxels of tiny2d with circle:24, against the point-by-point rule
    from qrmc.compile.walk.shifts import advance
    from support.walk_numpy import trace_target

    m = fine_tiny2d()
    f = m.table.fraction_bits
    rng = np.random.default_rng(1)
    cells = np.array(sorted(m.normals))
    pos = (cells[rng.integers(0, len(cells), 400)] << f) + rng.integers(0, 1 << f, (400, 2))
    w = rng.integers(0, m.table.count, 400)
    new = advance(m, pos, w)
    behind = 0
    for p, d, q in zip(pos, w, new):
        assert list(q) == trace_target(m, [int(v) for v in p], int(d))
        first = tuple((int(c) + int(s)) >> f for c, s in zip(p, m.table.shifts[d]))
        inside = all(0 <= v < 4 for v in first)
        behind += inside and first in m.normals and first != tuple(int(v) >> f for v in q)
    assert behind  # some walkers pass a surface voxel they meet from behind


def test_fine_table_on_tiny2d_leaks_through_walls_only_without_the_leak_rule(monkeypatch):
    from qrmc.compile.walk import shifts, trace_walk as tw

    def wall_leaks():
        m = fine_tiny2d()
        return sum(fate == "wall" for px in m.pixels for st in tw.trace_walk(m, px) for fate in st.absorbed.values())

    assert wall_leaks() == 0
    old = lambda model: np.repeat(shifts.surface_mask(model)[..., None], model.table.count, -1)  # noqa: E731
    monkeypatch.setattr(shifts, "trace_stops", old)  # the old rule: stop in any surface voxel
    monkeypatch.setattr(tw, "trace_stops", old)
    assert wall_leaks() > 0


def sample_marginals(psi, layout, names):
    """Distribution over the named one-qubit registers and `step` (the path block's inputs) and `out`."""
    qubits = [q for n in names if n in layout for q in layout[n].qubits]
    idx = np.arange(len(psi))
    key = sum(((idx >> q) & 1) << b for b, q in enumerate(qubits))
    return np.bincount(key, weights=np.abs(psi) ** 2, minlength=1 << len(qubits))


@pytest.mark.parametrize("table, most", [("circle:16", 2), pytest.param("circle:24", 4, marks=pytest.mark.slow)])
def test_absorbed_walkers_match_the_independent_numpy_model(table, most):
    # circle:24: walkers collide (main refused it, "not a permutation"); circle:16: corner walkers leave
    # through the wall (main refused it, "leaves the grid")
    from qrmc.compile.walk.trace_walk import trace_walk
    from support.walk_numpy import trace_fates

    m = fine_tiny2d(table=table)
    fates, checked = set(), 0
    for k, pixel in enumerate(m.pixels):
        ours = {(i, src): fate for i, st in enumerate(trace_walk(m, pixel)) for src, fate in st.absorbed.items()}
        theirs = {(i, src): fate for i, step in enumerate(trace_fates(m, pixel))
                  for src, (_, fate) in step.items() if fate != "live"}
        assert ours == theirs, pixel.cell
        fates |= set(ours.values())
        if not ours or checked == most:  # the oracles of pixels that absorb walkers (18 qubits: slow)
            continue
        checked += 1
        ch = k % 3
        o = assemble(m, pixel, ch)
        ref = reference_state(m, pixel, ch, o.layout)  # absorbed walkers on a flag qubit of its own
        names = [f"le{i}" for i in range(1, m.steps + 1)] + ["step", "out"]
        got = statevector(lower(o))
        assert np.max(np.abs(sample_marginals(got, o.layout, names) - sample_marginals(ref, o.layout, names))) < EXACT
        opt = optimize(o)
        p = probability_one(statevector(lower(opt)), opt.objective) if opt.ops else 0.0
        assert abs(p - probability_one(ref, o.objective)) < EXACT, pixel.cell
        assert abs(p - exponential_probability(m, pixel, ch)) < EXACT, pixel.cell
    assert fates == ({"collision"} if table == "circle:24" else {"collision", "wall"})


@pytest.mark.slow
def test_absorbed_walkers_in_the_history_walk_equal_the_exponential_reference():
    # 19-qubit oracles: the pixels of tiny2d with circle:16 whose walks absorb walkers
    from qrmc.compile.circuit.assemble_history import assemble_history
    from qrmc.compile.walk.trace_walk import trace_walk

    m = fine_tiny2d(walk="history", table="circle:16")
    pixels = [p for p in m.pixels if any(st.absorbed for st in trace_walk(m, p))][:3]
    assert pixels
    for k, pixel in enumerate(pixels):
        opt = optimize(assemble_history(m, pixel, k % 3))
        p = probability_one(statevector(lower(opt)), opt.objective) if opt.ops else 0.0
        assert abs(p - exponential_probability(m, pixel, k % 3)) < EXACT, pixel.cell


def test_absorbed_walkers_are_parked_for_good_and_the_shift_stays_a_permutation():
    from qrmc.compile.circuit.trace_shift import trace_shift_ops
    from qrmc.compile.walk.trace_walk import trace_walk

    m = fine_tiny2d(table="circle:24")
    layout = assemble(m, m.pixels[0], 0).layout
    parked_any = False
    for pixel in [p for p in m.pixels if any(st.absorbed for st in trace_walk(m, p))][:4]:
        steps = trace_walk(m, pixel)
        ops = trace_shift_ops(m, pixel, layout)
        parked = set()
        for st, op in zip(steps, ops):
            assert len(set(st.moves.values())) == len(st.moves)  # injective
            assert parked <= st.support and not parked & set(st.moves)  # parked walkers stay put
            new = {st.moves[s] for s in st.absorbed}
            for p, _ in new:
                cell = m.voxel(p)
                assert m.coin_of[cell] < 0 and not m.scene.material_at(cell).is_surface and not m.le[cell].any()
            assert not new & {st.moves[s] for s in st.moves if s not in st.absorbed}
            for p, w in parked:  # the compiled gates leave every parked state where it is
                index = position_value(p, [len(layout[a].qubits) for a in "xy"])
                index |= w << sum(len(layout[a].qubits) for a in "xy")
                assert _trace(op, index) == index
            parked |= new
            parked_any |= bool(new)
    assert parked_any


@pytest.mark.slow
def test_fine_tables_compile_with_trace(tmp_path):
    text = open(scene_path("tiny2d")).read().replace("steps: 2", "steps: 2\nshift: trace")
    for table in ("circle:24", "circle:16"):
        path = tmp_path / f"fine{table[-2:]}.yaml"
        path.write_text(text.replace("directions: compass8", f"directions: {table}"))
        res = CliRunner().invoke(cli, ["compile", str(path), "-o", str(tmp_path / table[-2:]), "--quiet"])
        assert res.exit_code == 0, res.output
        assert (tmp_path / table[-2:] / "manifest.json").exists()


@pytest.mark.parametrize("name", ["tiny2d", pytest.param("mirror2d", marks=pytest.mark.slow),
                                  pytest.param("room2d", marks=pytest.mark.slow)])
def test_history_trace_equals_the_numpy_model_and_the_exponential_reference(name):
    from qrmc.compile.circuit.assemble_history import assemble_history
    from support.history_numpy import history_state

    m = build_walk(dataclasses.replace(load_scene(scene_path(name)), shift="trace", walk="history"))
    # room2d: 23-qubit oracles; every 9th pixel: air, walls, a light, a mirror corner and the block
    pixels = {"tiny2d": m.pixels[::3], "mirror2d": m.pixels[::5], "room2d": m.pixels[::9]}[name]
    for i, pixel in enumerate(pixels):
        ch = i % 3
        o = assemble_history(m, pixel, ch)
        exact = exponential_probability(m, pixel, ch)
        if name == "tiny2d":
            ref = history_state(m, pixel, ch, o.layout)
            assert np.max(np.abs(statevector(lower(o)) - ref)) < EXACT, pixel.cell
        opt = optimize(o)
        p = probability_one(statevector(lower(opt)), opt.objective) if opt.ops else 0.0
        assert abs(p - exact) < 1e-9, (pixel.cell, ch)


def test_trace_with_the_szegedy_walk_is_refused(scene_file, tmp_path):
    text = open(scene_path("tiny2d")).read().replace("steps: 2", "steps: 2\nshift: trace\nwalk: szegedy")
    res = CliRunner().invoke(cli, ["compile", scene_file(text, "sz.yaml"), "-o", str(tmp_path / "o"), "--quiet"])
    assert res.exit_code == 2 and "shift" in res.output and "szegedy" in res.output
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("table", ["circle:16", "circle:24"])
def test_absorbed_walkers_in_the_reference_equal_a_brute_force_enumeration(table):
    """exponential on tiny2d with circle:16 (corner walkers leave through the wall) and circle:24 (walkers
    collide), against every branch listed one by one with the written-out trace step and absorbing rule."""
    import itertools

    from qrmc.reference.exponential import exponential_expectations
    from support.walk_numpy import trace_fates

    m = fine_tiny2d(table=table)
    got = exponential_expectations(m)
    d, f = m.table.count, m.table.fraction_bits
    probs = [np.asarray(p) for p in m.transitions]
    for k, pixel in enumerate(m.pixels[::3]):
        fates = trace_fates(m, pixel)
        starts = [(w, 1 / d) for w in range(d)] if pixel.kind == "air" else [(pixel.direction, 1.0)]
        total = np.zeros(3)
        for w0, q in starts:
            for choice in itertools.product(range(d), repeat=m.steps):
                prob, pos, w, through, value = q, tuple(m.start_position(pixel.cell)), w0, np.ones(3), np.zeros(3)
                for i, w_new in enumerate(choice, start=1):
                    c = m.coin_of[tuple(p >> f for p in pos)]
                    prob *= probs[c][w_new, w] if c >= 0 else float(w_new == w)
                    if prob == 0:
                        break
                    pos, fate = fates[i - 1][(pos, w_new)]
                    if fate != "live":
                        prob *= not any(choice[i:])  # absorbed: counted once, on its branch of later 0s
                        break
                    vox = tuple(p >> f for p in pos)
                    value = value + through * m.le[vox]
                    through = through * m.lr[vox]
                    w = w_new
                total += prob * value
        assert np.allclose(got[3 * k], total, atol=1e-12), pixel.cell


def test_montecarlo_absorbs_as_the_exponential_reference():
    from qrmc.reference.sampled_walks import montecarlo_lightmap

    m = fine_tiny2d(table="circle:24")
    want = exponential_lightmap(m)
    got, err = montecarlo_lightmap(m, 4000, seed=3)
    z = (got - want) / np.maximum(err, 1e-12)
    ok = np.isfinite(want)
    assert np.all(np.abs(z[ok]) < 5) and np.mean(z[ok] ** 2) < 2.5


def test_the_leak_rule_leaves_every_shipped_compass8_map_unchanged(monkeypatch):
    from qrmc.compile.walk import shifts

    names = ["tiny2d", "mirror2d", "room2d", "glossy2d"]
    new = {n: exponential_lightmap(model(n)) for n in names}
    monkeypatch.setattr(shifts, "surface_or_air_pass", lambda is_surface, came_from_air, stop_here: ~is_surface)
    for n in names:  # the old rule: stop in the first surface voxel
        old = exponential_lightmap(model(n))
        assert np.array_equal(np.isnan(old), np.isnan(new[n]))
        assert np.nanmax(np.abs(old - new[n])) == 0.0, n
