"""`shift: trace` on camera scenes and the camera's physical reference: trace camera oracles against the
independent numpy statevector and the exponential reference; `pathtrace_camera_image` against a closed
furnace (known exactly) and a brute-force scalar path tracer written here (nearest box by slab tests)."""

import dataclasses
import math

import numpy as np
import pytest
from click.testing import CliRunner

from qrmc.cli import cli
from qrmc.compile.circuit.assemble import assemble
from qrmc.compile.circuit.lower import lower
from qrmc.compile.passes import optimize
from qrmc.compile.scene.loader import load_scene
from qrmc.compile.walk.camera import primary_rays
from qrmc.compile.walk.walk_model import build_walk, surface_normal
from qrmc.reference.exponential import exponential_expectations, exponential_probability
from qrmc.reference.pathtrace_camera import pathtrace_camera_image
from support.sim import statevector
from support.walk_numpy import probability_one, reference_state
from test_camera_oracles import SMALL

EXACT = 1e-12


@pytest.fixture(scope="module")
def small_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("tc") / "small.yaml"
    path.write_text(SMALL.replace("STEPS", "2").replace("RES", "4"))
    return str(path)


def small_model(path, shift):
    return build_walk(dataclasses.replace(load_scene(path), shift=shift))


@pytest.mark.parametrize("every, full", [(7, False), pytest.param(3, True, marks=pytest.mark.slow)])
def test_trace_camera_oracles_match_the_numpy_model_and_the_exponential_reference(small_path, every, full):
    trace, march = small_model(small_path, "trace"), small_model(small_path, "march")
    # trace reaches further than march on this scene, so the check is not the march one again
    assert np.max(np.abs(exponential_expectations(trace) - exponential_expectations(march))) > 0.01
    for k, pixel in enumerate(trace.pixels[::every]):
        ch = k % 3
        o = assemble(trace, pixel, ch)
        ref = reference_state(trace, pixel, ch, o.layout)
        if full and k == 0:  # the whole unoptimised state once (minutes on a loaded machine)
            assert np.max(np.abs(statevector(lower(o)) - ref)) < EXACT, pixel
        opt = optimize(o)
        p = probability_one(statevector(lower(opt)), opt.objective) if opt.ops else 0.0
        assert abs(p - probability_one(ref, o.objective)) < EXACT, pixel
        assert abs(p - exponential_probability(trace, pixel, ch)) < EXACT, pixel


FURNACE = """\
size: [4, 4, 4]
steps: 2
directions: cube26
boundary_normals: inward
materials:
  air: {type: air}
  glow: {type: lambertian, reflectance: [0.5, 0.25, 0.8], emission: [1, 2, 0.5]}
fill: glow
boxes:
  - {material: air, min: [1, 1, 1], max: [2, 2, 2]}
pixels:
  camera: {eye: [2.1, 1.9, 1.3], look_at: [1.7, 2.2, 3.9], up: [0, -1, 0], fov: 110, resolution: [4, 3]}
"""


@pytest.mark.parametrize("lobe", ["cosine", "uniform"])
def test_camera_pathtrace_in_a_closed_furnace_is_exact(tmp_path, lobe):
    # every wall emits Le and reflects r: each of the B bounces after x0 meets a wall, so every path is
    # Le + r Le (1 + r + ... + r^(B-1)) exactly; a path lost through an edge or corner would show
    path = tmp_path / "furnace.yaml"
    path.write_text(FURNACE)
    model = build_walk(load_scene(str(path)))
    le, r = np.array([1, 2, 0.5]), np.array([0.5, 0.25, 0.8])
    for bounces in (1, 3):
        values, err = pathtrace_camera_image(model, 300, seed=4, bounces=bounces, lobe=lobe)
        want = le + r * le * sum(r ** b for b in range(bounces))
        assert values.shape == (3, 4, 3)
        assert np.max(np.abs(values - want)) < 1e-12
        assert np.max(err) < 1e-12


def _nearest_box(lows, origin, d, current):
    """Brute force: the surface box the ray enters first (t >= 0, a crossing of positive length)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t0, t1 = (lows - origin) / d, (lows + 1 - origin) / d
    near = np.where(d == 0, np.where((origin >= lows) & (origin <= lows + 1), -np.inf, np.inf),
                    np.minimum(t0, t1))
    far = np.where(d == 0, np.where((origin >= lows) & (origin <= lows + 1), np.inf, -np.inf),
                   np.maximum(t0, t1))
    enter, leave = near.max(axis=1), far.min(axis=1)
    ok = (leave > enter + 1e-9) & (leave > 1e-9) & ~np.all(lows == current, axis=1)
    if not ok.any():
        return None
    i = np.flatnonzero(ok)[np.argmin(enter[ok])]
    return i, max(enter[i], 0.0), int(np.argmax(near[i]))


def _brute_force_image(model, samples, bounces, seed):
    scene = model.scene
    rng = np.random.default_rng(seed)
    lows = np.array([c for c in np.ndindex(*scene.size) if scene.material_at(c).is_surface], float)
    cells = [tuple(int(v) for v in c) for c in lows]
    le = {c: np.asarray(scene.material_at(c).emission, float) for c in cells}
    lr = {c: np.asarray(scene.material_at(c).reflectance, float) for c in cells}
    normal = {}
    for c in cells:
        n = surface_normal(scene, c)
        normal[c] = None if n is None else n / np.linalg.norm(n)

    def bounce(c, d, axis):
        v = rng.normal(size=3)
        out = normal[c] + v / np.linalg.norm(v)  # cosine-weighted about the normal
        face = np.zeros(3)
        face[axis] = -np.sign(d[axis])
        if out @ face < 0:
            out = out - 2 * (out @ face) * face
        return out / np.linalg.norm(out)

    rays = primary_rays(model.camera.camera)
    h, w, k, _ = rays.shape
    eye = np.asarray(model.camera.camera.eye, float)
    mean, err = np.zeros((h, w, 3)), np.zeros((h, w, 3))
    for row in range(h):
        for col in range(w):
            vals = np.zeros((samples, 3))
            for j in range(samples):
                d = rays[row, col, j % k]
                got = _nearest_box(lows, eye, d, np.full(3, -1.0))
                if got is None:
                    continue
                i, t, axis = got
                c = cells[i]
                vals[j] = le[c]
                if normal[c] is None:
                    continue
                origin, through, gathered = eye + t * d, lr[c].copy(), np.zeros(3)
                for b in range(bounces):
                    d = bounce(c, d, axis)
                    got = _nearest_box(lows, origin, d, np.array(c, float))
                    if got is None:
                        break
                    i, t, axis = got
                    c = cells[i]
                    gathered += through * le[c]
                    through = through * lr[c]
                    origin = origin + t * d
                vals[j] += gathered
            mean[row, col] = vals.mean(axis=0)
            err[row, col] = vals.std(axis=0, ddof=1) / math.sqrt(samples)
    return mean, err


def test_camera_pathtrace_equals_a_brute_force_tracer(small_path):
    model = small_model(small_path, "march")
    a, ea = pathtrace_camera_image(model, 4000, seed=1, bounces=2)
    b, eb = _brute_force_image(model, 600, bounces=2, seed=2)
    z = (a - b) / np.sqrt(ea ** 2 + eb ** 2 + 1e-30)
    assert np.all(np.abs(z) < 5), np.max(np.abs(z))
    assert np.mean(z ** 2) < 2.0  # about 1 when both estimate the same image
    assert np.max(b) > 0.3  # the light is seen


def test_cli_pathtrace_of_a_camera_scene(small_path, tmp_path):
    out = tmp_path / "pt.npy"
    res = CliRunner().invoke(cli, ["reference", small_path, "--method", "pathtrace", "--samples", "40",
                                   "--bounces", "2", "-o", str(out)])
    assert res.exit_code == 0, res.output
    img = np.load(out)
    want, _ = pathtrace_camera_image(small_model(small_path, "march"), 40, seed=0, bounces=2)
    assert img.shape == (4, 4, 3) and np.array_equal(img, want)
    res = CliRunner().invoke(cli, ["reference", small_path, "--method", "montecarlo", "-o", str(tmp_path / "m.npy")])
    assert res.exit_code == 2 and "--method" in res.output and not (tmp_path / "m.npy").exists()


@pytest.mark.parametrize("oracles", [False, pytest.param(True, marks=pytest.mark.slow)])
def test_corner_walkers_of_a_4cube_are_absorbed_as_the_numpy_model_says(tmp_path, oracles):
    # an air cell beside the corner: cube26 diagonals land on the corner voxels, whose inward corner normal
    # has outgoing directions that point out of the box (cornell3d's refusal at s >= 2 on main)
    from qrmc.compile.walk.trace_walk import trace_walk
    from support.walk_numpy import trace_fates

    path = tmp_path / "corner.yaml"
    path.write_text(SMALL.replace("STEPS", "2").split("pixels:")[0] + "pixels: {cells: [[1, 1, 1]]}\n")
    m = small_model(str(path), "trace")
    (pixel,) = m.pixels
    ours = {(i, s): fate for i, st in enumerate(trace_walk(m, pixel)) for s, fate in st.absorbed.items()}
    theirs = {(i, s): fate for i, step in enumerate(trace_fates(m, pixel)) for s, (_, fate) in step.items()
              if fate != "live"}
    assert ours == theirs and set(ours.values()) == {"wall"}
    assert np.all(np.isfinite(exponential_expectations(m)))  # main: "leaves the grid"
    for ch in range(3 if oracles else 0):  # 16-qubit oracles, 20 s each on a loaded machine
        o = assemble(m, pixel, ch)
        opt = optimize(o)
        p = probability_one(statevector(lower(opt)), opt.objective)
        assert abs(p - probability_one(reference_state(m, pixel, ch, o.layout), o.objective)) < EXACT
        # the coined walk's interference here, measured: below 2e-3 of the classical value
        assert abs(p - exponential_probability(m, pixel, ch)) < 2e-3


def test_emulated_paths_of_cornell3d_absorb_as_the_exponential_reference(tmp_path):
    # cornell3d at s = 2 with trace: hit [4, 4, 4]'s walkers reach the corner voxel and leave through it
    from conftest import scene_path
    from qrmc.compile.walk.path_samples import path_values, sample_paths
    from qrmc.compile.walk.trace_walk import grave_voxel

    path = tmp_path / "c2.yaml"
    path.write_text(open(scene_path("cornell3d")).read().replace("steps: 4", "steps: 2\nshift: trace"))
    m = build_walk(load_scene(str(path)))
    k = next(i for i, px in enumerate(m.pixels) if px.cell == (4, 4, 4) and px.direction == 13)
    want = exponential_expectations(m, (m.pixels[k],))[0]
    vox = sample_paths(m, k, 40000, seed=5)
    grave = np.all(vox == np.asarray(grave_voxel(m, m.pixels[k])), axis=-1)
    assert grave.any() and not grave[:, 0].any()  # absorbed at step 2 only, and then for good
    for ch in range(3):
        v = path_values(m, vox, ch)
        assert abs(v.mean() - want[ch]) < 5 * v.std() / np.sqrt(len(v)) + 1e-12, ch
