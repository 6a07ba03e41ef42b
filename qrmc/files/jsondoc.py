"""Reading qrmc's JSON documents (manifests, counts, settings): every problem names the file and line."""

from __future__ import annotations

import json
import os

from qrmc.errors import InputError

__all__ = ["read_json_document"]


def read_json_document(path, what: str, fmt: str, *, missing: str | None = None) -> dict:
    """A JSON mapping whose "format" is `fmt`; InputError naming the file (and line) otherwise."""
    path = os.fspath(path)
    try:
        with open(path, encoding="utf-8") as fh:
            doc = json.load(fh)
    except FileNotFoundError:
        raise InputError(missing or f"no {what} file", file=path) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read {what}: {exc}", file=path) from None
    except json.JSONDecodeError as exc:
        raise InputError(f"corrupt {what}: {exc.msg}", file=path, line=exc.lineno) from None
    if not isinstance(doc, dict) or doc.get("format") != fmt:
        raise InputError(f"not a qrmc {what} (expected format '{fmt}')", file=path, field="format")
    return doc
