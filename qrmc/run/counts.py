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
import os

from qrmc.errors import InputError
from qrmc.files.jsondoc import read_json_document
from qrmc.run.estimators.angles import amplitude_from_angle
from qrmc.run.estimators.intervals import two_sided_z
from qrmc.run.estimators.likelihood import likelihood_region

__all__ = ["COUNTS_FORMAT", "read_counts", "estimate_from_records", "estimate_folder"]

COUNTS_FORMAT = "qrmc-counts/1"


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
        if name not in known_files:
            raise InputError(f"'{name}' is not an oracle of this compile folder", file=path, field=f"{where}.file")
        if isinstance(k, bool) or not isinstance(k, int) or k < 0:
            raise InputError(f"expected a Grover power k >= 0, got {k!r}", file=path, field=f"{where}.k")
        if not isinstance(counts, dict) or not counts or set(counts) - {"0", "1"}:
            raise InputError("expected counts keyed by the objective bit, '0' and/or '1' (the file measures "
                             f"one bit into c[0]), got keys {sorted(counts) if isinstance(counts, dict) else counts!r}",
                             file=path, field=f"{where}.counts")
        for bit, n in counts.items():
            if isinstance(n, bool) or not isinstance(n, int) or n < 0:
                raise InputError(f"expected a count >= 0, got {n!r}", file=path, field=f"{where}.counts.{bit}")
        shots = counts.get("0", 0) + counts.get("1", 0)
        if shots == 0:
            raise InputError("no shots recorded", file=path, field=f"{where}.counts")
        out.setdefault(name, []).append((k, shots, counts.get("1", 0)))
    return out


def estimate_from_records(records, confidence: float = 0.95) -> tuple[float, float, float, int]:
    """(a, low, high, oracle calls) by maximum likelihood over any (k, shots, ones) records."""
    z = two_sided_z(confidence)
    t_hat, low, high = likelihood_region(list(records), 0.0, 1.0, z * z / 2)
    calls = sum(shots * (2 * k + 1) for k, shots, _ in records)
    a = amplitude_from_angle(t_hat)
    return a, min(a, amplitude_from_angle(low)), max(a, amplitude_from_angle(high)), calls


def estimate_folder(folder, counts_path, out_dir=None, confidence: float = 0.95) -> dict:
    """Estimates for every oracle that has counts; writes estimates.jsonl and lightmap.npy."""
    import numpy as np

    from qrmc.files.atomic import write_text_atomic
    from .oracle_files import read_oracles
    from .results import assemble_lightmap

    manifest, entries = read_oracles(folder)
    by_file = {e.file: e for e in entries}
    counts = read_counts(counts_path, set(by_file))
    records = []
    for name, recs in counts.items():
        e = by_file[name]
        a, low, high, calls = estimate_from_records(recs, confidence)
        records.append({"file": name, "pixel": list(e.pixel), "channel": e.channel, "estimate": a,
                        "ci": [low, high], "value": e.value_offset + e.value_scale * a,
                        "value_ci": [e.value_offset + e.value_scale * low, e.value_offset + e.value_scale * high], "oracle_calls": calls,
                        "records": [list(r) for r in recs], "estimator": "mle-counts"})
    out_dir = os.fspath(out_dir or os.path.join(os.fspath(folder), "estimate"))
    os.makedirs(out_dir, exist_ok=True)
    write_text_atomic(os.path.join(out_dir, "estimates.jsonl"), "".join(json.dumps(r) + "\n" for r in records))
    lm = assemble_lightmap(manifest["scene"]["size"], records, "value")
    tmp = os.path.join(out_dir, "lightmap.tmp.npy")
    np.save(tmp, lm)
    os.replace(tmp, os.path.join(out_dir, "lightmap.npy"))
    return {"out_dir": out_dir, "estimated": len(records), "without_counts": len(entries) - len(records),
            "records": records}
