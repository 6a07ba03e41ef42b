"""Light-map images: valid PNGs of the right size, clipped tone mapping, NaN gray, atomic writes."""

from __future__ import annotations

import os

import numpy as np
import pytest
from PIL import Image

from qrmc.report import images
from qrmc.report.images import (NAN_RGB, TONE_MAP, save_comparison_png, save_interpolated_png,
                         save_lightmap_png)


def _open(path):
    with Image.open(path) as img:
        assert img.format == "PNG"
        img.load()
        return np.asarray(img.convert("RGB"))


def _lightmap():
    # values[x, y, c], 4 x 2 cells
    v = np.zeros((4, 2, 3))
    v[0, 0] = [0.25, 0.5, 1.0]   # 64, 128 (round(127.5) to even), 255
    v[3, 0] = [1.5, 3.0, 0.0]    # above 1: saturates, 1.5 * 255 = 382.5 must not wrap to 126
    v[1, 1] = np.nan             # no pixel: gray
    v[2, 1] = [-0.2, 0.1, 0.9]   # negative clipped to 0; 25.5 -> 26 (to even), 229.5 -> 230
    return v


def _cell(rgb, x, y, px=32):
    block = rgb[y * px:(y + 1) * px, x * px:(x + 1) * px]
    assert (block == block[0, 0]).all()  # nearest neighbour: one colour per cell
    return tuple(int(c) for c in block[0, 0])


def test_lightmap_png(tmp_path):
    out = tmp_path / "map.png"
    info = save_lightmap_png(_lightmap(), out)
    rgb = _open(out)
    assert rgb.shape == (2 * 32, 4 * 32, 3)  # rows = y, columns = x
    assert (info.width, info.height) == (128, 64) and info.path == str(out)
    assert _cell(rgb, 0, 0) == (64, 128, 255)
    assert _cell(rgb, 3, 0) == (255, 255, 0)
    assert _cell(rgb, 1, 1) == NAN_RGB
    assert _cell(rgb, 2, 1) == (0, 26, 230)
    assert _cell(rgb, 0, 1) == (0, 0, 0)
    assert "clip" in info.tone_map and info.tone_map.startswith(TONE_MAP)
    assert sorted(os.listdir(tmp_path)) == ["map.png"]


def test_lightmap_scale_and_cell_size(tmp_path):
    v = np.full((2, 2, 3), 1.0)
    info = save_lightmap_png(v, tmp_path / "s.png", scale=4.0, cell_px=5)
    rgb = _open(tmp_path / "s.png")
    assert rgb.shape == (10, 10, 3) and (rgb == 64).all()  # 255 / 4 = 63.75
    assert "scale = 4" in info.tone_map
    with pytest.raises(ValueError, match="scale"):
        save_lightmap_png(v, tmp_path / "t.png", scale=0)


def test_three_d_layers_side_by_side(tmp_path):
    v = np.zeros((4, 4, 2, 3))
    v[:, :, 1] = 1.0
    info = save_lightmap_png(v, tmp_path / "z.png")  # gap: 32 // 4 = 8 gray columns
    rgb = _open(tmp_path / "z.png")
    assert rgb.shape == (128, 2 * 128 + 8, 3) and info.details["layers"] == 2
    assert (rgb[:, :128] == 0).all() and (rgb[:, 128:136] == NAN_RGB).all() and (rgb[:, 136:] == 255).all()
    info = save_interpolated_png(v, tmp_path / "zi.png", factor=4)
    assert _open(tmp_path / "zi.png").shape == (16, 2 * 16 + 1, 3)


def test_interpolated_png_is_bilinear_between_cell_centres(tmp_path):
    factor = 8
    v = np.zeros((4, 2, 3))
    v[:, :, :] = (np.arange(4) / 4.0)[:, None, None]  # a ramp in x, constant in y
    info = save_interpolated_png(v, tmp_path / "ramp.png", factor=factor)
    rgb = _open(tmp_path / "ramp.png").astype(int)
    assert rgb.shape == (2 * factor, 4 * factor, 3) and (info.width, info.height) == (32, 16)
    # output column i has its centre at (i + 0.5) / factor cells; cell values sit at j + 0.5
    t = np.clip((np.arange(4 * factor) + 0.5) / factor - 0.5, 0, 3)
    expected = np.round(255 * t / 4.0)
    for row in rgb:
        assert np.abs(row[:, 0] - expected).max() <= 1
    assert (rgb[:, 0, 0] == 0).all()  # left of the first centre: constant extension
    assert len(np.unique(rgb[0, :, 0])) > 4  # smooth, not four blocks


def test_interpolated_png_nan_cells(tmp_path):
    v = np.full((4, 4, 3), 0.2)
    v[1, 2] = np.nan
    v[3, 3] = 5.0
    save_interpolated_png(v, tmp_path / "n.png", factor=4)
    rgb = _open(tmp_path / "n.png")
    assert (rgb[8:12, 4:8] == NAN_RGB).all()           # the NaN cell's own area
    assert (rgb[4:8, 0:4] == 51).all()                 # neighbours are not contaminated (0.2 * 255)
    assert (rgb[15, 15] == 255).all()                  # 5.0 saturates


def test_comparison_png(tmp_path):
    ref = np.zeros((4, 4, 3))
    qua = np.full((4, 4, 3), 0.1)
    qua[2, 1] = 0.3
    ref[0, 0] = np.nan
    info = save_comparison_png(ref, qua, tmp_path / "cmp.png", titles=("classical", "quantum", None))
    rgb = _open(tmp_path / "cmp.png")
    assert rgb.shape[1] > 2 * rgb.shape[0]  # three panels side by side
    assert (info.width, info.height) == (rgb.shape[1], rgb.shape[0])
    assert info.details["error_max"] == pytest.approx(0.09)
    assert info.details["error_mean"] == pytest.approx((14 * 0.01 + 0.09) / 15)
    info = save_comparison_png(ref, qua, tmp_path / "abs.png", error="absolute")
    assert info.details["error_max"] == pytest.approx(0.3)
    with pytest.raises(ValueError, match="differ in shape"):
        save_comparison_png(ref, qua[:2], tmp_path / "bad.png")
    assert not (tmp_path / "bad.png").exists()


def test_bad_values_write_nothing(tmp_path):
    with pytest.raises(ValueError, match="shape"):
        save_lightmap_png(np.zeros((4, 4)), tmp_path / "x.png")
    assert os.listdir(tmp_path) == []


def test_failed_write_leaves_no_partial_file(tmp_path, monkeypatch):
    target = tmp_path / "keep.png"
    save_lightmap_png(np.zeros((2, 2, 3)), target)
    before = target.read_bytes()

    def broken_save(self, fp, *args, **kwargs):
        fp.write(b"\x89PNG partial")
        raise OSError("disk full")

    monkeypatch.setattr(Image.Image, "save", broken_save)
    with pytest.raises(OSError, match="disk full"):
        save_lightmap_png(np.ones((2, 2, 3)), target)
    with pytest.raises(OSError, match="disk full"):
        save_interpolated_png(np.ones((2, 2, 3)), tmp_path / "new.png")
    assert target.read_bytes() == before
    assert sorted(os.listdir(tmp_path)) == ["keep.png"]

    from matplotlib.figure import Figure

    def broken_savefig(self, fp, *args, **kwargs):
        fp.write(b"\x89PNG partial")
        raise OSError("disk full")

    monkeypatch.setattr(Figure, "savefig", broken_savefig)
    with pytest.raises(OSError, match="disk full"):
        save_comparison_png(np.zeros((2, 2, 3)), np.ones((2, 2, 3)), tmp_path / "cmp.png")
    assert sorted(os.listdir(tmp_path)) == ["keep.png"]


def test_tone_map_function():
    out = images.tone_map(np.array([[0.0, 0.5, 2.0], [np.nan, 0.0, 0.0]]))
    assert out.dtype == np.uint8
    assert out[0].tolist() == [0, 128, 255] and tuple(out[1]) == NAN_RGB
