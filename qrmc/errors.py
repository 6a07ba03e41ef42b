"""One error hierarchy; the CLI maps each class to its exit code."""

from __future__ import annotations

__all__ = ["QrmcError", "InputError", "RunFailure", "EXIT_OK", "EXIT_FAILURE", "EXIT_INPUT"]

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_INPUT = 2


class QrmcError(Exception):
    """Base of every error qrmc raises on purpose."""

    exit_code = EXIT_FAILURE


class InputError(QrmcError, ValueError):
    """Bad input: names the file, the field (and line when known) and what was expected.

    Also a ValueError, so library callers that catch ValueError for bad arguments keep working.
    """

    exit_code = EXIT_INPUT

    def __init__(self, message: str, *, file: str | None = None, field: str | None = None,
                 line: int | None = None):
        self.file = file
        self.field = field
        self.line = line
        self.message = message
        where = ""
        if file:
            where = f"{file}:{line}: " if line else f"{file}: "
        elif line:
            where = f"line {line}: "
        what = f"{field}: " if field else ""
        super().__init__(f"{where}{what}{message}")

    def __reduce__(self):  # keep file, field and line across process boundaries (worker pools)
        return (_rebuild, (type(self), self.message, {"file": self.file, "field": self.field, "line": self.line}))


class RunFailure(QrmcError):
    """A failure while running (simulator crash, I/O error mid-run); names the file when known."""

    exit_code = EXIT_FAILURE

    def __init__(self, message: str, *, file: str | None = None):
        self.file = file
        self.message = message
        super().__init__(f"{file}: {message}" if file else message)

    def __reduce__(self):
        return (_rebuild, (type(self), self.message, {"file": self.file}))


def _rebuild(cls, message, kwargs):
    return cls(message, **kwargs)
