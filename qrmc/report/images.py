"""Light-map images: the light map itself, a bilinear enlargement (thesis Fig. 5.1d), and the
reference / quantum / error comparison (thesis Fig. 5.1a-c).

Layout: a light map is an array values[x, y, c] (2D scenes) or values[x, y, z, c] (3D), c = RGB.  In
an image, row = y (row 0 at the top, as the scene files draw it) and column = x.  A 3D light map is
drawn as its z layers side by side, z = 0 on the left, separated by a gap drawn in the NaN gray.

Tone mapping (one operator everywhere, recorded as TONE_MAP and in every SavedImage):
    "clip": v / scale, clipped to [0, 1], linear (no gamma), then round(255 * v) to 8 bits.
scale defaults to 1.0, so a value of 1 (a light of emission 1 seen directly) is white and anything
brighter saturates to 255 instead of wrapping around.  NaN cells (no pixel there, e.g. interior
voxels) are drawn in the neutral gray NAN_RGB.  Note that this gray equals a value of about 0.502.

PNG files are written with Pillow (light map, enlargement) or matplotlib's Agg canvas (comparison),
always atomically: into a temporary file in the target's folder, then os.replace.  On any error the
temporary file is removed and an existing file at the target is left as it was.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from qrmc.errors import InputError
from qrmc.files.atomic import write_atomic

__all__ = ["TONE_MAP", "NAN_RGB", "SavedImage", "tone_map", "save_lightmap_png", "save_interpolated_png",
           "save_comparison_png", "ERROR_KINDS"]

TONE_MAP = "clip: v / scale clipped to [0, 1], linear (no gamma), round(255 v) to 8 bits"
NAN_RGB = (128, 128, 128)
ERROR_KINDS = ("squared", "absolute")


@dataclass(frozen=True)
class SavedImage:
    path: str
    width: int
    height: int
    tone_map: str  # TONE_MAP with the scale used
    details: dict = field(default_factory=dict)


def _check_values(values, name: str = "values") -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    if arr.ndim not in (3, 4) or arr.shape[-1] != 3:
        raise InputError(f"{name}: expected a light map of shape (X, Y, 3) or (X, Y, Z, 3), "
                         f"got shape {arr.shape}")
    if min(arr.shape[:-1]) < 1:
        raise InputError(f"{name}: empty light map of shape {arr.shape}")
    return arr


def _check_scale(scale) -> float:
    if scale is None:
        return 1.0
    s = float(scale)
    if not np.isfinite(s) or s <= 0:
        raise InputError(f"expected a positive finite scale, got {scale!r}")
    return s


def _tone_label(scale: float) -> str:
    return f"{TONE_MAP}; scale = {scale:g}"


def tone_map(values, scale=None) -> np.ndarray:
    """uint8 RGB of the same shape: clip(v / scale, 0, 1) * 255 rounded; NaN -> NAN_RGB."""
    s = _check_scale(scale)
    arr = np.asarray(values, dtype=float)
    nan = np.isnan(arr).any(axis=-1)
    with np.errstate(invalid="ignore"):
        v = np.clip(np.nan_to_num(arr, nan=0.0) / s, 0.0, 1.0)
    out = np.round(v * 255.0).astype(np.uint8)
    out[nan] = NAN_RGB
    return out


def _layers(arr: np.ndarray) -> list[np.ndarray]:
    """The (X, Y, C) layers: one for 2D, one per z for 3D."""
    return [arr] if arr.ndim == 3 else [arr[:, :, z] for z in range(arr.shape[2])]


def _side_by_side(images: list[np.ndarray], gap: int) -> np.ndarray:
    """Join (H, W, 3) uint8 images left to right with `gap` columns of NAN_RGB between them."""
    if len(images) == 1:
        return images[0]
    h = images[0].shape[0]
    sep = np.empty((h, gap, 3), np.uint8)
    sep[...] = NAN_RGB
    parts = []
    for k, im in enumerate(images):
        if k:
            parts.append(sep)
        parts.append(im)
    return np.concatenate(parts, axis=1)


def _save_rgb(rgb: np.ndarray, path) -> str:
    from PIL import Image

    image = Image.fromarray(np.ascontiguousarray(rgb), mode="RGB")
    return write_atomic(path, lambda fh: image.save(fh, format="PNG"))


def _positive_int(v, name: str) -> int:
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)) or v < 1:
        raise InputError(f"expected {name} to be a positive whole number, got {v!r}")
    return int(v)


def save_lightmap_png(values, path, *, scale=None, cell_px: int = 32, gap_px: int | None = None
                      ) -> SavedImage:
    """The light map as a PNG, one block of cell_px x cell_px pixels per cell (nearest neighbour).

    Size: (X * cell_px) x (Y * cell_px) for 2D; for 3D, Z such images side by side with gap_px
    (default cell_px // 4, at least 1) gray columns between them.  Tone mapping: see TONE_MAP.
    """
    arr = _check_values(values)
    s = _check_scale(scale)
    cell_px = _positive_int(cell_px, "cell_px")
    gap = max(1, cell_px // 4) if gap_px is None else _positive_int(gap_px, "gap_px")
    images = []
    for layer in _layers(arr):
        rgb = tone_map(layer, s).transpose(1, 0, 2)  # (Y, X, 3): row = y, column = x
        images.append(np.repeat(np.repeat(rgb, cell_px, axis=0), cell_px, axis=1))
    rgb = _side_by_side(images, gap)
    out = _save_rgb(rgb, path)
    return SavedImage(out, rgb.shape[1], rgb.shape[0], _tone_label(s),
                      {"cell_px": cell_px, "layers": len(images)})


def _axis_samples(n: int, factor: int):
    """For n cells enlarged by factor: left corner index, right index and weight of the right one.

    Output pixel i has its centre at (i + 0.5) / factor cells; cell values sit at cell centres
    j + 0.5, so it lies at t = (i + 0.5) / factor - 0.5 in cell-centre coordinates, clamped to
    [0, n - 1] (constant extension beyond the outer centres).
    """
    t = np.clip((np.arange(n * factor) + 0.5) / factor - 0.5, 0.0, n - 1)
    lo = np.minimum(np.floor(t).astype(np.int64), max(n - 2, 0))
    hi = np.minimum(lo + 1, n - 1)
    return lo, hi, t - lo


def bilinear_layer(layer: np.ndarray, factor: int) -> np.ndarray:
    """(X * factor, Y * factor, C) bilinear enlargement of an (X, Y, C) layer of cell values.

    NaN cells stay NaN over their own area; elsewhere the interpolation uses only the finite corner
    values, with the bilinear weights renormalised over them.
    """
    nx, ny = layer.shape[:2]
    x0, x1, fx = _axis_samples(nx, factor)
    y0, y1, fy = _axis_samples(ny, factor)
    finite = np.isfinite(layer).all(axis=-1)
    clean = np.where(finite[..., None], layer, 0.0)
    num = np.zeros((len(x0), len(y0), layer.shape[-1]))
    den = np.zeros((len(x0), len(y0)))
    for xi, wx in ((x0, 1.0 - fx), (x1, fx)):
        for yi, wy in ((y0, 1.0 - fy), (y1, fy)):
            w = np.outer(wx, wy) * finite[np.ix_(xi, yi)]
            num += w[..., None] * clean[np.ix_(xi, yi)]
            den += w
    with np.errstate(invalid="ignore", divide="ignore"):
        out = num / den[..., None]
    out[den <= 0] = np.nan
    own = np.repeat(np.repeat(finite, factor, axis=0), factor, axis=1)
    out[~own] = np.nan
    return out


def save_interpolated_png(values, path, factor: int = 32, *, scale=None, gap_px: int | None = None
                          ) -> SavedImage:
    """A (X * factor) x (Y * factor) image by bilinear interpolation of the cell values (Fig. 5.1d).

    Values are interpolated first and tone-mapped after (TONE_MAP).  3D: each z layer is enlarged on
    its own (no interpolation across z) and the layers are placed side by side.
    """
    arr = _check_values(values)
    s = _check_scale(scale)
    factor = _positive_int(factor, "factor")
    gap = max(1, factor // 4) if gap_px is None else _positive_int(gap_px, "gap_px")
    images = [tone_map(bilinear_layer(layer, factor), s).transpose(1, 0, 2) for layer in _layers(arr)]
    rgb = _side_by_side(images, gap)
    out = _save_rgb(rgb, path)
    return SavedImage(out, rgb.shape[1], rgb.shape[0], _tone_label(s),
                      {"factor": factor, "layers": len(images), "interpolation": "bilinear"})


def _cells_for_axes(arr: np.ndarray) -> np.ndarray:
    """(X, Y[, Z], C) -> (Y, X', C) for imshow, 3D layers side by side with a one-cell NaN gap."""
    parts = []
    for k, layer in enumerate(_layers(arr)):
        if k:
            parts.append(np.full((1,) + layer.shape[1:], np.nan))
        parts.append(layer)
    return np.concatenate(parts, axis=0).transpose(1, 0, 2)


def save_comparison_png(reference, quantum, path, titles=("reference", "quantum", None), *,
                        scale=None, error: str = "squared", dpi: int = 100) -> SavedImage:
    """Reference, quantum and per-cell error side by side, with a colour bar for the error.

    Both light maps are tone-mapped with the same scale (TONE_MAP).  The error of a cell is the mean
    over RGB of (quantum - reference)**2 ("squared", the thesis' Fig. 5.1c) or of |quantum - reference|
    ("absolute"); cells NaN in either map are gray.  titles: three strings (None: the default title).
    details of the result hold the largest and the mean error over finite cells.
    """
    ref = _check_values(reference, "reference")
    qua = _check_values(quantum, "quantum")
    if ref.shape != qua.shape:
        raise InputError(f"reference and quantum light maps differ in shape: {ref.shape} vs {qua.shape}")
    if error not in ERROR_KINDS:
        raise InputError(f"unknown error kind {error!r}; expected one of: {', '.join(ERROR_KINDS)}")
    titles = tuple(titles)
    if len(titles) != 3:
        raise InputError(f"expected three titles, got {len(titles)}")
    s = _check_scale(scale)
    dpi = _positive_int(dpi, "dpi")
    diff = qua - ref
    err = np.mean(diff ** 2 if error == "squared" else np.abs(diff), axis=-1)
    default_err = "squared error (mean over RGB)" if error == "squared" else "absolute error (mean over RGB)"
    titles = tuple(d if t is None else str(t) for t, d in zip(titles, ("reference", "quantum", default_err)))
    finite = np.isfinite(err)
    emax = float(err[finite].max()) if finite.any() else float("nan")
    emean = float(err[finite].mean()) if finite.any() else float("nan")

    from matplotlib import colormaps
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    rows, cols = _cells_for_axes(err[..., None]).shape[:2]
    panel_w = float(np.clip(3.6 * cols / rows, 2.0, 8.0))
    fig = Figure(figsize=(3 * panel_w + 1.2, 4.2), dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, 3)
    for ax, arr, title in zip(axes[:2], (ref, qua), titles[:2]):
        ax.imshow(tone_map(_cells_for_axes(arr), s), interpolation="nearest")
        ax.set_title(title)
    cmap = colormaps["magma"].with_extremes(bad=np.array(NAN_RGB) / 255.0)
    err_img = _cells_for_axes(err[..., None])[..., 0]
    im = axes[2].imshow(np.ma.masked_invalid(err_img), cmap=cmap, interpolation="nearest",
                        vmin=0.0, vmax=emax if np.isfinite(emax) and emax > 0 else 1.0)
    axes[2].set_title(titles[2])
    fig.colorbar(im, ax=axes[2], shrink=0.9)
    for ax in axes:
        ax.set_xticks([])
        ax.set_yticks([])
    out = write_atomic(path, lambda fh: fig.savefig(fh, format="png", dpi=dpi))
    from PIL import Image

    with Image.open(out) as img:
        width, height = img.size
    return SavedImage(out, width, height, _tone_label(s),
                      {"error": error, "error_max": emax, "error_mean": emean})
