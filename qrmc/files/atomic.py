"""Atomic writes: a file or folder that exists under its final name is complete."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import stat
import tempfile
from contextlib import contextmanager

from qrmc.errors import InputError

__all__ = ["write_atomic", "write_bytes_atomic", "write_text_atomic", "write_json_atomic", "save_npy_atomic", "staged_directory", "sha256_text", "sha256_file"]


def sha256_text(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def sha256_file(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def write_atomic(path, write) -> str:
    """Call write(binary file) on a temporary sibling of `path`, then rename it into place.

    The one permission rule for every file qrmc writes: a new file gets 0666 & ~umask, as
    open() would give it; a file it replaces keeps its mode.  A symlink at `path` is replaced
    by the file, never written through.  On any error the temporary file is removed and
    `path` is left as it was.
    """
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    try:
        st = os.lstat(path)
        mode = stat.S_IMODE(st.st_mode) if stat.S_ISREG(st.st_mode) else 0o666 & ~_umask()
    except FileNotFoundError:
        mode = 0o666 & ~_umask()
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", dir=folder)
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def write_bytes_atomic(path, data: bytes) -> str:
    return write_atomic(path, lambda fh: fh.write(data))


def write_text_atomic(path, text: str) -> str:
    return write_atomic(path, lambda fh: fh.write(text.encode("utf-8")))


def save_npy_atomic(path, array) -> str:
    """A .npy file (numpy.save's format, no pickled objects) written atomically."""
    import numpy as np  # only callers that save arrays pay for numpy

    return write_atomic(path, lambda fh: np.save(fh, array, allow_pickle=False))


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_json_atomic(path, data) -> str:
    return write_text_atomic(path, json.dumps(data, indent=2, sort_keys=False) + "\n")


@contextmanager
def staged_directory(final, *, rule=None, protect=(), cleaned: list | None = None):
    """Yield a temporary sibling folder; on success it replaces `final` whole, on error it vanishes.

    `final` must be missing, an empty folder, or (with `rule`, an output_folder.OutputRule) a folder qrmc
    wrote; anything else is an InputError before any work.  Staging folders that an interrupted run left
    beside `final` are deleted first and their paths appended to `cleaned`."""
    from .output_folder import (STAGING_MARKER, OutputRule, check_replaceable, clean_stale_stages, mark_stage,
                                stage_prefixes)

    final = os.path.abspath(os.fspath(final))
    parent = os.path.dirname(final)
    check_replaceable(final, rule or OutputRule("a qrmc output"), protect)
    try:
        os.makedirs(parent, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create the output folder's parent: {exc.strerror}", file=parent) from None
    removed = clean_stale_stages(final)
    if cleaned is not None:
        cleaned.extend(removed)
    stage_prefix, old_prefix = stage_prefixes(final)
    try:
        stage = tempfile.mkdtemp(prefix=stage_prefix, dir=parent)
    except OSError as exc:
        raise InputError(f"cannot write beside the output folder: {exc.strerror}", file=parent) from None
    try:
        lock = mark_stage(stage, final, lock=True)
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    try:
        os.chmod(stage, 0o777 & ~_umask())
        yield stage
        old = None
        if os.path.exists(final):
            check_replaceable(final, rule or OutputRule("a qrmc output"), protect)  # it may have changed
        try:
            if os.path.exists(final):
                old = tempfile.mkdtemp(prefix=old_prefix, dir=parent)
                os.rmdir(old)
                mark_stage(final, final, lock=False)  # a kill before the rmtree below leaves a cleanable copy
                os.replace(final, old)
            os.replace(stage, final)
            os.unlink(os.path.join(final, STAGING_MARKER))
        except OSError as exc:
            raise InputError(f"cannot replace the output folder: {exc.strerror}", file=final) from None
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    finally:
        os.close(lock)
    if old:
        shutil.rmtree(old, ignore_errors=True)
