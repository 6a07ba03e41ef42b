"""One `qrmc run` per results folder: an advisory lock whose file says who holds it."""

from __future__ import annotations

import datetime
import fcntl
import json
import os
import socket
from contextlib import contextmanager

from qrmc.errors import InputError

__all__ = ["LOCK_NAME", "folder_lock"]

LOCK_NAME = "run.lock"


@contextmanager
def folder_lock(folder, what: str = "qrmc run"):
    """Hold an exclusive flock on folder/run.lock (released when the process ends, even on a crash).

    A second holder gets an InputError naming the pid, host and start time of the first.  The
    file is never deleted: removing it would let two runs lock two different files.
    """
    path = os.path.join(os.fspath(folder), LOCK_NAME)
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0), 0o666)
    except OSError as exc:
        raise InputError(f"cannot create the lock file: {exc.strerror or exc}", file=path) from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        try:
            holder = json.loads(os.read(fd, 4096).decode("utf-8", "replace") or "{}")
        except ValueError:
            holder = {}
        os.close(fd)
        who = (f"pid {holder.get('pid', '?')} on {holder.get('host', '?')}, started {holder.get('started', '?')}"
               if isinstance(holder, dict) else "unknown")
        raise InputError(f"another {what} is writing to this results folder ({who}); wait for it to finish "
                         "or use another --out folder", file=os.fspath(folder)) from None
    try:
        os.ftruncate(fd, 0)
        info = {"pid": os.getpid(), "host": socket.gethostname(), "what": what,
                "started": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")}
        os.pwrite(fd, (json.dumps(info) + "\n").encode(), 0)
        yield path
    finally:
        os.close(fd)  # closing drops the flock
