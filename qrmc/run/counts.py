"""Counts measured anywhere, fed back: the counts file format and the estimate it gives.

Format (docs/providers.md), JSON:

    {"format": "qrmc-counts/1",
     "counts": [{"file": "px_1_1_r.qasm", "k": 0, "counts": {"0": 912, "1": 88}}, ...]}

`file` is an oracle listed in the compile folder's manifest, `k` the Grover power of the circuit that was
run (the files `qrmc grover` writes), and `counts` maps the measured value of the objective bit c[0] to
how often it was seen.  Any number of entries per file, any powers: the estimate is the maximum-likelihood
amplitude over all of them, with a likelihood-ratio interval (the MLAE statistics of Suzuki et al. 2020).
"""

from __future__ import annotations

import json
import math
import os

from qrmc.errors import InputError
from qrmc.files.jsondoc import read_json_document
from qrmc.run.estimators.angles import amplitude_from_angle, prob_one
from qrmc.run.estimators.intervals import two_sided_z
from qrmc.run.estimators.likelihood import likelihood_region, pooled
from qrmc.run.estimators.posterior import GridPosterior, mode_note

__all__ = ["COUNTS_FORMAT", "MAX_K", "MAX_SHOTS", "FIT_ALPHA", "read_counts", "estimate_from_records",
           "goodness_of_fit", "estimate_folder"]

COUNTS_FORMAT = "qrmc-counts/1"
# (2k+1)·theta in double precision loses about (2k+1)·1e-16 rad: beyond k = 2^20 that error reaches
# 1e-9 of the angle, and no device runs a million Grover iterations.
MAX_K = 2**20
# Counts are exact in double precision (the likelihood's arithmetic) up to 2^53.
MAX_SHOTS = 2**53
# A fit this unlikely under one amplitude is reported: the counts contradict each other.
FIT_ALPHA = 1e-3
OUTPUT_NAMES = ("estimates.jsonl", "lightmap.npy", "image.npy")  # image.npy: camera scenes


def read_counts(path, known_files: set[str]) -> dict[str, list[tuple[int, int, int]]]:
    """{file: [(k, shots, ones), ...]}; every problem names the counts file and the entry."""
    path = os.fspath(path)
    doc = read_json_document(path, "counts file", COUNTS_FORMAT)
    entries = doc.get("counts")
    if not isinstance(entries, list) or not entries:
        raise InputError("expected a non-empty list", file=path, field="counts")
    out: dict[str, list] = {}
    for i, e in enumerate(entries):
        where = f"counts[{i}]"
        if not isinstance(e, dict) or set(e) - {"file", "k", "counts"}:
            raise InputError("expected a mapping with file, k and counts", file=path, field=where)
        name, k, counts = e.get("file"), e.get("k"), e.get("counts")
        if not isinstance(name, str) or name not in known_files:
            shown = repr(name) if len(repr(name)) <= 60 else repr(name)[:60] + "..."
            raise InputError(f"{shown} is not an oracle file of this compile folder", file=path,
                             field=f"{where}.file")
        if isinstance(k, bool) or not isinstance(k, int) or not 0 <= k <= MAX_K:
            shown = k if not isinstance(k, int) or abs(k) < 10**30 else f"a {len(str(abs(k)))}-digit number"
            raise InputError(f"expected a Grover power 0 <= k <= {MAX_K} (2^20: beyond it (2k+1)·theta loses "
                             f"precision and no device runs such circuits), got {shown!r}", file=path,
                             field=f"{where}.k")
        if not isinstance(counts, dict) or not counts or set(counts) - {"0", "1"}:
            keys = sorted(counts)[:4] if isinstance(counts, dict) else type(counts).__name__
            raise InputError("expected counts keyed by the objective bit, '0' and/or '1' (the file measures "
                             f"one bit into c[0]), got {keys!r}", file=path, field=f"{where}.counts")
        for bit, n in counts.items():
            if isinstance(n, bool) or not isinstance(n, int) or not 0 <= n <= MAX_SHOTS:
                shown = n if not isinstance(n, int) or abs(n) < 10**30 else f"a {len(str(abs(n)))}-digit number"
                raise InputError(f"expected a count 0 <= n <= 2^53 (counts are exact in double precision up "
                                 f"to there), got {shown!r}", file=path, field=f"{where}.counts.{bit}")
        shots = counts.get("0", 0) + counts.get("1", 0)
        if shots == 0:
            raise InputError("no shots recorded", file=path, field=f"{where}.counts")
        if shots > MAX_SHOTS:
            raise InputError("more than 2^53 shots in one entry", file=path, field=f"{where}.counts")
        out.setdefault(name, []).append((k, shots, counts.get("1", 0)))
    return out


def goodness_of_fit(records, t_hat: float) -> dict | None:
    """Deviance of one amplitude against the saturated model (one Pr(1) per power k).

    G = 2 sum [h ln(h / m p_k) + (m - h) ln((m - h) / m (1 - p_k))] is asymptotically chi-square
    with (distinct k) - 1 degrees of freedom; None when there is only one k (nothing to test).
    """
    from scipy.special import xlogy
    from scipy.stats import chi2

    groups = pooled(records)
    df = len(groups) - 1
    if df < 1:
        return None
    g = 0.0
    for n, m, h in groups:  # pooled gives n = 2k + 1
        p = float(prob_one((n - 1) // 2, t_hat))
        g += 2.0 * (xlogy(h, h / m) - xlogy(h, p) + xlogy(m - h, (m - h) / m) - xlogy(m - h, 1.0 - p))
    g = max(float(g), 0.0) if math.isfinite(g) else math.inf
    return {"deviance": g, "df": df, "p_value": float(chi2.sf(g, df))}


def estimate_from_records(records, confidence: float = 0.95) -> tuple[float, float, float, int]:
    """(a, low, high, oracle calls) by maximum likelihood over any (k, shots, ones) records."""
    a, low, high, calls, _ = _estimate(records, confidence)
    return a, low, high, calls


def _check_confidence(confidence) -> None:
    if not (isinstance(confidence, (int, float)) and math.isfinite(confidence) and 0 < confidence < 1):
        raise InputError(f"expected a confidence level strictly between 0 and 1, got {confidence!r}",
                         field="--confidence")


def _estimate(records, confidence):
    _check_confidence(confidence)
    z = two_sided_z(confidence)
    records = list(records)
    t_hat, low, high = likelihood_region(records, 0.0, 1.0, z * z / 2)
    calls = sum(shots * (2 * k + 1) for k, shots, _ in records)
    a = amplitude_from_angle(t_hat)
    return (a, min(a, amplitude_from_angle(low)), max(a, amplitude_from_angle(high)), calls,
            goodness_of_fit(records, t_hat))


def estimate_folder(folder, counts_path, out_dir=None, confidence: float = 0.95) -> dict:
    """Estimates for every oracle that has counts; writes estimates.jsonl and lightmap.npy (image.npy for
    a camera scene).

    An oracle whose counts no single amplitude explains (goodness_of_fit p < FIT_ALPHA) gets a
    `warning` in its record and in the returned `warnings`.
    """
    from qrmc.files.atomic import save_npy_atomic, write_text_atomic
    from .oracle_files import read_oracles
    from .preflight import check_results_folder
    from .results import assemble_lightmap

    _check_confidence(confidence)
    manifest, entries = read_oracles(folder)
    by_file = {e.file: e for e in entries}
    counts = read_counts(counts_path, set(by_file))
    default = out_dir is None
    out_dir = os.fspath(out_dir or os.path.join(os.fspath(folder), "estimate"))
    check_results_folder(os.fspath(folder), out_dir, default=default, names=OUTPUT_NAMES)
    records, warnings, notes = [], [], []
    for name, recs in counts.items():
        e = by_file[name]
        a, low, high, calls, fit = _estimate(recs, confidence)
        rec = {"file": name, "pixel": list(e.pixel), "channel": e.channel, "estimate": a,
               "ci": [low, high], "value": e.value_offset + e.value_scale * a,
               "value_ci": [e.value_offset + e.value_scale * low, e.value_offset + e.value_scale * high],
               "oracle_calls": calls,
               "records": [list(r) for r in recs], "estimator": "mle-counts", "fit": fit}
        note = _mode_note(recs, a, confidence)
        if note:  # aliases: counts at a few powers are where they occur
            rec["notes"] = [note]
            notes.append(f"{name}: {note}")
        if fit is not None and fit["p_value"] < FIT_ALPHA:
            rec["warning"] = (f"no single amplitude explains these counts (deviance {fit['deviance']:.4g} on "
                              f"{fit['df']} df, p = {fit['p_value']:.2g}); the interval is not trustworthy: "
                              "check the device's noise and that each count belongs to its file and k")
            warnings.append(f"{name}: {rec['warning']}")
        records.append(rec)
    write_text_atomic(os.path.join(out_dir, "estimates.jsonl"), "".join(json.dumps(r) + "\n" for r in records))
    if "camera" in manifest:  # camera hits share voxels: the image, not a light map
        from .camera_image import camera_image
        save_npy_atomic(os.path.join(out_dir, "image.npy"), camera_image(manifest["camera"], records))
    else:
        save_npy_atomic(os.path.join(out_dir, "lightmap.npy"), assemble_lightmap(manifest["scene"]["size"], records))
    return {"out_dir": out_dir, "estimated": len(records), "without_counts": len(entries) - len(records),
            "warnings": warnings, "notes": notes, "records": records}


def _mode_note(records, a: float, confidence: float) -> str | None:
    """The estimators' note on separate posterior modes (posterior.mode_note), for counted records."""
    if not any(k for k, _, _ in records):
        return None
    return mode_note(GridPosterior.from_records(records), a, confidence, "mle-counts")
