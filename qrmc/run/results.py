"""Results: one JSON line per pixel and channel, appended as each finishes, so a run can resume."""

from __future__ import annotations

import json
import os

import numpy as np

from qrmc.errors import InputError
from qrmc.files.atomic import write_json_atomic

__all__ = ["RESULTS_NAME", "SETTINGS_NAME", "ResultLog", "assemble_lightmap"]

RESULTS_NAME = "results.jsonl"
SETTINGS_NAME = "run.json"


class ResultLog:
    """Append-only JSONL; a torn last line (crash mid-write) is ignored and rewritten on resume."""

    def __init__(self, folder, settings: dict, *, fresh: bool = False):
        self.folder = os.fspath(folder)
        os.makedirs(self.folder, exist_ok=True)
        self.path = os.path.join(self.folder, RESULTS_NAME)
        settings_path = os.path.join(self.folder, SETTINGS_NAME)
        if fresh:
            for p in (self.path, settings_path):
                if os.path.exists(p):
                    os.remove(p)
        if os.path.exists(settings_path):
            with open(settings_path, encoding="utf-8") as fh:
                old = json.load(fh)
            if old != settings:
                changed = sorted(k for k in set(old) | set(settings) if old.get(k) != settings.get(k))
                raise InputError(f"results here were made with other settings ({', '.join(changed)}); "
                                 "use another --out folder or --fresh", file=settings_path)
        else:
            write_json_atomic(settings_path, settings)
        self.done = self._read()

    def _read(self) -> dict[str, dict]:
        done = {}
        if not os.path.exists(self.path):
            return done
        with open(self.path, encoding="utf-8") as fh:
            lines = fh.read().split("\n")
        good = []
        for line in lines:
            if not line.strip():
                continue
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                continue  # torn line from an interrupted write
            done[rec["file"]] = rec
            good.append(line)
        with open(self.path, "w", encoding="utf-8") as fh:  # drop torn lines before appending
            fh.write("".join(g + "\n" for g in good))
        return done

    def append(self, record: dict) -> None:
        with open(self.path, "a", encoding="utf-8") as fh:
            fh.write(json.dumps(record) + "\n")
            fh.flush()
            os.fsync(fh.fileno())
        self.done[record["file"]] = record


def assemble_lightmap(size, records, key: str = "value") -> np.ndarray:
    out = np.full(tuple(size) + (3,), np.nan)
    for rec in records:
        if rec.get(key) is not None:
            out[tuple(rec["pixel"]) + ("rgb".index(rec["channel"]),)] = rec[key]
    return out
