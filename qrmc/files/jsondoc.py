"""Reading qrmc's input files (manifests, counts, settings, QASM): regular files only, size-capped,
and every problem names the file and line."""

from __future__ import annotations

import json
import os
import stat

from qrmc.errors import InputError

__all__ = ["MAX_DOCUMENT_BYTES", "read_regular_bytes", "parse_json_text", "read_json_document"]

# Far above any document qrmc writes (room2d's manifest is ~150 kB); a cap keeps /dev/zero, a FIFO
# or a runaway file from reading until memory runs out.
MAX_DOCUMENT_BYTES = 256 * 1024 * 1024


def read_regular_bytes(path, what: str, *, max_bytes: int = MAX_DOCUMENT_BYTES,
                       missing: str | None = None) -> bytes:
    """The bytes of a regular file of at most `max_bytes`; InputError naming the file otherwise.

    Opened non-blocking so that a FIFO is refused instead of waiting for a writer.
    """
    path = os.fspath(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except FileNotFoundError:
        raise InputError(missing or f"no {what} file", file=path) from None
    except OSError as exc:
        raise InputError(f"cannot read {what}: {exc.strerror or exc}", file=path) from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            kind = "a folder" if stat.S_ISDIR(st.st_mode) else "not a regular file"
            raise InputError(f"cannot read {what}: {kind} (expected a regular file)", file=path)
        if st.st_size > max_bytes:
            raise InputError(f"{what} is {st.st_size} bytes, more than the {max_bytes}-byte limit", file=path)
        with os.fdopen(fd, "rb", closefd=False) as fh:
            data = fh.read(max_bytes + 1)
        if len(data) > max_bytes:
            raise InputError(f"{what} is more than the {max_bytes}-byte limit", file=path)
        return data
    except OSError as exc:
        raise InputError(f"cannot read {what}: {exc.strerror or exc}", file=path) from None
    finally:
        os.close(fd)


def _no_constant(name):
    raise ValueError(f"{name} is not a JSON number")


def parse_json_text(data: bytes | str, path: str, what: str):
    """json.loads with qrmc's rules: UTF-8, no NaN/Infinity, bounded nesting."""
    try:
        text = data.decode("utf-8") if isinstance(data, bytes) else data
    except UnicodeDecodeError as exc:
        raise InputError(f"cannot read {what}: not UTF-8 ({exc.reason} at byte {exc.start})", file=path) from None
    try:
        return json.loads(text, parse_constant=_no_constant)
    except json.JSONDecodeError as exc:
        raise InputError(f"corrupt {what}: {exc.msg}", file=path, line=exc.lineno) from None
    except RecursionError:
        raise InputError(f"corrupt {what}: nested too deeply", file=path) from None
    except ValueError as exc:  # NaN/Infinity, or an integer of more digits than Python converts
        raise InputError(f"corrupt {what}: {exc}", file=path) from None


def read_json_document(path, what: str, fmt: str, *, missing: str | None = None,
                       max_bytes: int = MAX_DOCUMENT_BYTES) -> dict:
    """A JSON mapping whose "format" is `fmt`; InputError naming the file (and line) otherwise."""
    path = os.fspath(path)
    doc = parse_json_text(read_regular_bytes(path, what, max_bytes=max_bytes, missing=missing), path, what)
    if not isinstance(doc, dict) or doc.get("format") != fmt:
        raise InputError(f"not a qrmc {what} (expected format '{fmt}')", file=path, field="format")
    return doc
