"""The sampled reference: converges to the exact one, is reproducible, and streams are independent."""

from __future__ import annotations

import numpy as np
import pytest

from qrmc.reference import (WalkLeftGridError, exponential_lightmap, montecarlo_lightmap,
                            montecarlo_paths, montecarlo_pixel, pixel_stream)
from qrmc.reference.sampled_walks import CHUNK

from .helpers import scene_model, shipped_model

# Emissive fog in the odd columns: the air pixels (2,3) and (4,3) see identical neighbourhoods, so
# with steps: 1 their path values have the same distribution: f = 1 unless the first move is
# vertical (2 of 8 directions), i.e. Bernoulli(3/4), in every channel.
STRIPES = """\
    size: [8, 8]
    steps: 1
    directions: compass8
    materials:
      air:  {type: air}
      glow: {type: air, emission: 1.0}
      wall: {type: lambertian, reflectance: 0.5}
    legend: {".": air, "e": glow, "w": wall}
    layers:
      - |
        wwwwwwww
        we.e.e.w
        we.e.e.w
        we.e.e.w
        we.e.e.w
        we.e.e.w
        we.e.e.w
        wwwwwwww
    """


@pytest.mark.parametrize("name", ["tiny2d", "mirror2d"])
def test_converges_to_exponential(name):
    model = shipped_model(name)
    exact = exponential_lightmap(model)
    values, err = montecarlo_lightmap(model, 4000, seed=20240611)
    cells = np.isfinite(exact)
    assert np.isfinite(values[cells]).all() and np.isfinite(err[cells]).all()
    random = cells & (err > 0)
    z = (values[random] - exact[random]) / err[random]
    assert np.abs(z).max() < 5.0
    assert 0.3 < np.mean(z ** 2) < 3.0  # the standard errors are of the right size
    # cells whose paths all have one value are sampled without error
    fixed = cells & (err == 0)
    np.testing.assert_allclose(values[fixed], exact[fixed], atol=1e-12)


def test_hand_value_and_stderr(tmp_path):
    model = scene_model(tmp_path, STRIPES, name="stripes")
    n = CHUNK + 3000  # more than one block of paths
    value, err = montecarlo_pixel(model, (2, 3), 0, n, seed=5)
    p = 3 / 4
    assert err == pytest.approx(np.sqrt(p * (1 - p) / n), rel=0.05)
    assert abs(value - p) < 5 * np.sqrt(p * (1 - p) / n)


def test_reproducible_given_the_seed(tmp_path):
    model = shipped_model("tiny2d")
    a = montecarlo_lightmap(model, 300, seed=11)
    b = montecarlo_lightmap(model, 300, seed=11)
    c = montecarlo_lightmap(model, 300, seed=12)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    assert not np.array_equal(np.nan_to_num(a[0]), np.nan_to_num(c[0]))


def test_pixel_agrees_with_its_lightmap_entry():
    model = shipped_model("mirror2d")
    values, err = montecarlo_lightmap(model, 500, seed=3)
    for cell, ch in [((1, 1), 0), ((2, 2), 2), ((1, 3), 1)]:
        v, e = montecarlo_pixel(model, cell, ch, 500, seed=3)
        assert (v, e) == (values[cell + (ch,)], err[cell + (ch,)])
        paths = montecarlo_paths(model, cell, ch, 500, seed=3)
        assert paths.shape == (500,) and paths.mean() == pytest.approx(v, abs=1e-12)


def test_every_pixel_and_channel_has_its_own_stream(tmp_path):
    model = scene_model(tmp_path, STRIPES, name="stripes")
    n = 4000
    a = montecarlo_paths(model, (2, 3), 0, n, seed=9)
    b = montecarlo_paths(model, (4, 3), 0, n, seed=9)
    g = montecarlo_paths(model, (2, 3), 1, n, seed=9)
    for x, y in [(a, b), (a, g)]:
        assert not np.array_equal(x, y)  # one integer seed per pixel would make these identical
        assert abs(np.corrcoef(x, y)[0, 1]) < 5 / np.sqrt(n)
    for x in (a, b, g):
        assert abs(x.mean() - 0.75) < 5 * np.sqrt(0.75 * 0.25 / n)


def test_streams_are_spawned_by_pixel_index():
    # pixel k, channel c uses SeedSequence(seed).spawn(K)[k].spawn(3)[c]
    root = np.random.SeedSequence(42)
    children = root.spawn(16)
    for k, c in [(0, 0), (5, 2), (15, 1)]:
        expected = np.random.default_rng(children[k].spawn(3)[c]).random(8)
        np.testing.assert_array_equal(pixel_stream(42, k, c).random(8), expected)
    assert not np.array_equal(pixel_stream(42, 1, 0).random(8), pixel_stream(43, 1, 0).random(8))


def test_argument_errors(tmp_path):
    model = shipped_model("tiny2d")
    with pytest.raises(ValueError, match="seed"):
        montecarlo_lightmap(model, 10, seed=None)
    with pytest.raises(ValueError, match="samples"):
        montecarlo_lightmap(model, 0, seed=1)
    v, e = montecarlo_pixel(model, (1, 1), 0, 1, seed=1)
    assert np.isfinite(v) and np.isnan(e)
    open_model = scene_model(tmp_path, """\
        size: [2, 2]
        steps: 1
        directions: compass4
        materials:
          air: {type: air}
        fill: air
        """, name="open")
    with pytest.raises(WalkLeftGridError):
        montecarlo_lightmap(open_model, 100, seed=1)

