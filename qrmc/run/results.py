"""Results: one JSON line per pixel and channel, appended as each finishes, so a run can resume.

A resumed record is used only when it is the result of this compile folder's file, as it is now,
under the same settings: `verify_record` checks it against its manifest entry and file hash and
checks its numbers are self-consistent; anything else is recomputed.
"""

from __future__ import annotations

import json
import math
import os

import numpy as np

from qrmc.errors import InputError, RunFailure
from qrmc.files.atomic import write_json_atomic, write_text_atomic
from qrmc.files.jsondoc import parse_json_text, read_regular_bytes
from .estimators import ESTIMATORS

__all__ = ["RESULTS_NAME", "SETTINGS_NAME", "RUN_FORMAT", "ResultLog", "verify_record", "assemble_lightmap"]

RESULTS_NAME = "results.jsonl"
SETTINGS_NAME = "run.json"
RUN_FORMAT = "qrmc-run/1"
_REL = 1e-12


def _close(a, b) -> bool:
    return isinstance(a, (int, float)) and not isinstance(a, bool) and math.isclose(a, b, rel_tol=_REL,
                                                                                     abs_tol=1e-300)


def _unit(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and 0.0 <= x <= 1.0


def _int(x) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


def _circuit_record(r) -> bool:
    """[k, shots, ones] of Q^k A, or [k, shots, ones, scale, good] of Q^k A_s (a diluted oracle)."""
    if not (isinstance(r, list) and len(r) in (3, 5) and all(map(_int, r[:3])) and r[0] >= 0 and r[1] >= 1
            and 0 <= r[2] <= r[1]):
        return False
    return len(r) == 3 or (isinstance(r[3], float) and 0.0 < r[3] < 1.0 and _int(r[4]) and r[4] in (0, 1))


def verify_record(rec: dict, entry, settings: dict) -> str | None:
    """None if `rec` is a result of `entry` (an OracleEntry) under `settings`; else why not."""
    if rec.get("pixel") != list(entry.pixel) or rec.get("channel") != entry.channel:
        return "pixel or channel differs from the manifest"
    if rec.get("sha256") != entry.sha256:
        return "made from another version of the file"
    if rec.get("mode") != settings.get("mode") or rec.get("estimator") != settings.get("estimator"):
        return "made with another mode or estimator"
    if rec.get("estimator_options", {}) != settings.get("estimator_options", {}):
        return "made with other estimator options"
    current = ESTIMATORS.get(settings.get("estimator"))
    design = rec.get("estimator_design", 1)
    if current is not None and (not _int(design) or design != current.design):
        return f"made by another design of {settings.get('estimator')} (an earlier qrmc)"
    circuits = rec.get("records")
    if not isinstance(circuits, list) or not circuits or not all(map(_circuit_record, circuits)):
        return ("its circuit records are not [k >= 0, shots >= 1, 0 <= ones <= shots] "
                "(with scale in (0, 1) and good in {0, 1} for a diluted circuit)")
    calls = rec.get("oracle_calls")
    if not _int(calls) or calls != sum(r[1] * (2 * r[0] + 1) for r in circuits):
        return "oracle_calls does not match its circuit records"
    if settings.get("max_oracle_calls") is not None and calls > settings["max_oracle_calls"]:
        return "more oracle calls than the budget"
    est, ci = rec.get("estimate"), rec.get("ci")
    if not (_unit(est) and isinstance(ci, list) and len(ci) == 2 and all(map(_unit, ci))
            and ci[0] <= est <= ci[1]):
        return "estimate or interval outside [0, 1], or the estimate outside its interval"
    scale, off = entry.value_scale, getattr(entry, "value_offset", 0.0)  # offset: a camera hit's Le(x0)
    vci = rec.get("value_ci")
    if not (_close(rec.get("value"), off + scale * est) and isinstance(vci, list) and len(vci) == 2
            and _close(vci[0], off + scale * ci[0]) and _close(vci[1], off + scale * ci[1])):
        return "value is not value_offset + value_scale * estimate"
    exact = rec.get("exact_a")
    if exact is None:
        if settings.get("noise") is None or rec.get("exact_value") is not None:
            return "exact value missing"
    elif not (_unit(exact) and _close(rec.get("exact_value"), off + scale * exact)):
        return "exact value inconsistent"
    return None


class ResultLog:
    """Append-only JSONL plus run.json (settings, which compile, accepted edits).

    `ResultLog(...)` only reads and verifies; `commit()` writes run.json and drops the lines that
    will not be reused, so nothing is written before every input has been checked.
    """

    def __init__(self, folder, settings: dict, entries, *, source: dict, fresh: bool = False):
        self.folder = os.fspath(folder)
        self.path = os.path.join(self.folder, RESULTS_NAME)
        self.settings_path = os.path.join(self.folder, SETTINGS_NAME)
        self.settings = settings
        self.source = source
        self.fresh = fresh
        self.entries = {e.file: e for e in entries}
        self.done: dict[str, dict] = {}
        self.recomputed: dict[str, str] = {}  # file -> why its old record is not reused
        self._lines: list[str] = []
        self._rewrite = False
        if not fresh and os.path.lexists(self.settings_path):
            self._check_settings()
            self._read()
        elif not fresh and os.path.lexists(self.path):
            raise InputError(f"results without their {SETTINGS_NAME}: cannot tell how they were made; use "
                             "another --out folder or --fresh", file=self.path)

    def _check_settings(self) -> None:
        path = self.settings_path
        doc = parse_json_text(read_regular_bytes(path, "run settings"), path, "run settings")
        if not isinstance(doc, dict) or doc.get("format") != RUN_FORMAT or not isinstance(doc.get("settings"), dict):
            raise InputError(f"not a qrmc run settings file (expected format '{RUN_FORMAT}'); use another "
                             "--out folder or --fresh", file=path, field="format")
        old = doc["settings"]
        if old != self.settings:
            changed = sorted(k for k in set(old) | set(self.settings) if old.get(k) != self.settings.get(k))
            raise InputError(f"results here were made with other settings ({', '.join(changed)}); "
                             "use another --out folder or --fresh", file=path, field="settings")
        before = doc.get("source") if isinstance(doc.get("source"), dict) else {}
        if before.get("scene_sha256") != self.source.get("scene_sha256"):
            raise InputError(f"results here come from a compile of another (or an edited) scene (was {before.get('folder')!r}, "
                             f"scene sha256 {str(before.get('scene_sha256'))[:12]}...; now "
                             f"{str(self.source.get('scene_sha256'))[:12]}...); use another --out folder or "
                             "--fresh", file=path, field="source")

    def _read(self) -> None:
        if not os.path.lexists(self.path):
            return
        data = read_regular_bytes(self.path, "results file")
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError:
            raise InputError("not UTF-8; use --fresh to start over", file=self.path) from None
        lines = text.split("\n")
        last = max((i for i, line in enumerate(lines) if line.strip()), default=-1)
        for i, line in enumerate(lines):
            if not line.strip():
                continue
            try:
                rec = json.loads(line, parse_constant=lambda c: float("nan"))
            except (json.JSONDecodeError, RecursionError, ValueError):
                if i == last:  # torn line from an interrupted write
                    self._rewrite = True
                    continue
                raise InputError("corrupt results line (not JSON); use --fresh to start over",
                                 file=self.path, line=i + 1) from None
            if not isinstance(rec, dict):
                raise InputError(f"expected a JSON object per line, got {type(rec).__name__}; use --fresh to "
                                 "start over", file=self.path, line=i + 1)
            name = rec.get("file")
            entry = self.entries.get(name) if isinstance(name, str) else None
            why = "not a file of this compile folder" if entry is None else (
                "listed twice" if name in self.done else verify_record(rec, entry, self.settings))
            if why is not None:
                if isinstance(name, str) and name in self.entries and name not in self.done:
                    self.recomputed[name] = why
                self._rewrite = True
                continue
            self.recomputed.pop(name, None)
            self.done[name] = rec
            self._lines.append(line)

    def commit(self, accepted_edits: list[dict]) -> None:
        """Write run.json and the results file with only the reused lines."""
        try:
            os.makedirs(self.folder, exist_ok=True)
            if self.fresh and os.path.lexists(self.path):
                os.remove(self.path)
            elif self._rewrite:
                write_text_atomic(self.path, "".join(g + "\n" for g in self._lines))
            write_json_atomic(self.settings_path, {"format": RUN_FORMAT, "settings": self.settings,
                                                   "source": self.source, "accepted_edits": accepted_edits})
        except OSError as exc:
            raise RunFailure(f"cannot write results: {exc}", file=self.folder) from None

    def append(self, record: dict) -> None:
        try:
            fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0), 0o666)
            with os.fdopen(fd, "a", encoding="utf-8") as fh:
                fh.write(json.dumps(record) + "\n")
                fh.flush()
                os.fsync(fh.fileno())
        except OSError as exc:
            raise RunFailure(f"cannot append a result: {exc}", file=self.path) from None
        self.done[record["file"]] = record


def assemble_lightmap(size, records, key: str = "value") -> np.ndarray:
    out = np.full(tuple(size) + (3,), np.nan)
    for rec in records:
        if rec.get(key) is not None:
            out[tuple(rec["pixel"]) + ("rgb".index(rec["channel"]),)] = rec[key]
    return out
