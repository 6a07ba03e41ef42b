"""YAML values that remember their file, field path and line, so every error can name all three."""

from __future__ import annotations

import math
import os
import re
import stat
from dataclasses import dataclass

import yaml
from yaml.constructor import SafeConstructor

from qrmc.errors import InputError

__all__ = ["Node", "load_yaml_file", "load_yaml_text", "excerpt", "read_text_file", "MAX_YAML_BYTES", "MAX_EXCERPT"]

MAX_YAML_BYTES = 4 << 20  # a 64x64x64 scene's layers are 0.3 MB; anything near this is not a scene
MAX_EXCERPT = 60  # characters of a user's value shown in an error
MAX_MESSAGE = 300  # characters of any error message about a node
# What users write as a float that YAML 1.1 reads as text: 1e6, 1.0e6, 1E-3 (no dot, or an unsigned exponent).
_FLOAT_TEXT = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")


# libyaml when present: linear in nesting depth (the pure-Python scanner is quadratic: "[" * 5000 took 28 s)
# and it refuses nesting beyond 1000 levels itself.
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def excerpt(value) -> str:
    """The repr of a user's value, cut to MAX_EXCERPT characters: errors never echo a whole file."""
    text = repr(value)
    return text if len(text) <= MAX_EXCERPT else text[:MAX_EXCERPT - 1] + "\u2026"


@dataclass
class Node:
    """A YAML node plus where it came from; accessors check types and raise InputError."""

    raw: yaml.Node
    file: str
    path: str

    @property
    def line(self) -> int:
        return self.raw.start_mark.line + 1

    def error(self, message: str) -> InputError:
        if len(message) > MAX_MESSAGE:  # a message that names a user's value never echoes all of it
            message = message[:MAX_MESSAGE - 1] + "\u2026"
        return InputError(message, file=self.file, field=self.path or None, line=self.line)

    # --- kinds -------------------------------------------------------------------------------
    def is_map(self) -> bool:
        return isinstance(self.raw, yaml.MappingNode)

    def is_list(self) -> bool:
        return isinstance(self.raw, yaml.SequenceNode)

    def is_scalar(self) -> bool:
        return isinstance(self.raw, yaml.ScalarNode)

    def _child(self, raw: yaml.Node, key: str) -> Node:
        if len(key) > MAX_EXCERPT:
            key = key[:MAX_EXCERPT - 1] + "\u2026"
        path = f"{self.path}.{key}" if self.path and not key.startswith("[") else f"{self.path}{key}"
        return Node(raw, self.file, path)

    # --- mappings ----------------------------------------------------------------------------
    def mapping(self, allowed: set[str] | None = None, required: set[str] = frozenset()) -> dict[str, Node]:
        if not self.is_map():
            raise self.error(f"expected a mapping, got {self._kind()}")
        out: dict[str, Node] = {}
        for k, v in self.raw.value:
            if not isinstance(k, yaml.ScalarNode):
                raise Node(k, self.file, self.path).error("mapping keys must be plain names")
            key = str(k.value)
            if key in out:
                raise Node(k, self.file, self.path).error(f"duplicate key {excerpt(key)}")
            if allowed is not None and key not in allowed:
                raise Node(k, self.file, self._child(k, key).path).error(
                    f"unknown key {excerpt(key)}; expected one of: {', '.join(sorted(allowed))}")
            out[key] = self._child(v, key)
        missing = sorted(required - out.keys())
        if missing:
            raise self.error(f"missing required key '{missing[0]}'")
        return out

    def items(self) -> list[Node]:
        if not self.is_list():
            raise self.error(f"expected a list, got {self._kind()}")
        return [self._child(v, f"[{i}]") for i, v in enumerate(self.raw.value)]

    # --- scalars -----------------------------------------------------------------------------
    def value(self):
        if not self.is_scalar():
            raise self.error(f"expected a single value, got {self._kind()}")
        return _construct(self)

    def string(self) -> str:
        v = self.value()
        if not isinstance(v, str):
            raise self.error(f"expected text, got {excerpt(v)}")
        return v

    def integer(self, minimum: int | None = None) -> int:
        v = self.value()
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.error(f"expected a whole number, got {excerpt(v)}")
        if minimum is not None and v < minimum:
            raise self.error(f"expected a whole number >= {minimum}, got {v}")
        return v

    def number(self) -> float:
        v = self.value()
        if isinstance(v, str) and not self.raw.style and _FLOAT_TEXT.fullmatch(v):  # plain: None or ""
            v = float(v)  # a plain (unquoted) 1e6 is a number to anyone but YAML 1.1
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.error(f"expected a number, got {excerpt(v)}")
        try:
            v = float(v)
        except OverflowError:
            raise self.error(f"expected a finite number, got {excerpt(v)}") from None
        if not math.isfinite(v):
            raise self.error(f"expected a finite number, got {excerpt(v)}")
        return v

    def numbers(self, length: int | None = None) -> list[float]:
        vals = [n.number() for n in self.items()]
        if length is not None and len(vals) != length:
            raise self.error(f"expected a list of {length} numbers, got {len(vals)}")
        return vals

    def _kind(self) -> str:
        if self.is_map():
            return "a mapping"
        if self.is_list():
            return "a list"
        return excerpt(_construct(self))


def _construct(node: Node):
    """The Python value of a scalar node (YAML 1.1 safe types); a bad tag or value is an InputError."""
    try:
        return SafeConstructor().construct_object(node.raw, deep=True)
    except (yaml.YAMLError, ValueError, TypeError, OverflowError) as exc:
        problem = getattr(exc, "problem", None) or str(exc)
        raise node.error(f"cannot read this value ({problem[:MAX_EXCERPT]})") from None


def load_yaml_text(text: str, file: str) -> Node:
    try:
        raw = yaml.compose(text, Loader=_LOADER)
    except RecursionError:
        raise InputError("not valid YAML for a scene: nested too deeply", file=file) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(exc, "problem", None) or str(exc)
        raise InputError(f"not valid YAML: {problem}", file=file, line=line) from None
    if raw is None or (isinstance(raw, yaml.ScalarNode) and raw.tag == "tag:yaml.org,2002:null"):
        raise InputError("the file is empty; expected a YAML mapping", file=file)
    return Node(raw, file, "")


def read_text_file(path: str, limit: int = MAX_YAML_BYTES) -> str:
    """A regular file's UTF-8 text, at most `limit` bytes: never a device, FIFO or folder (they hang or never end)."""
    path = str(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))  # a FIFO must not block the open
    except OSError as exc:
        raise InputError(f"cannot read file: {exc.strerror}", file=path) from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise InputError("expected a regular file (not a folder, device or pipe)", file=path)
        with os.fdopen(fd, "rb", closefd=False) as fh:
            data = fh.read(limit + 1)
    except OSError as exc:
        raise InputError(f"cannot read file: {exc.strerror}", file=path) from None
    finally:
        os.close(fd)
    if len(data) > limit:
        raise InputError(f"the file is larger than {limit >> 20} MiB; a scene or table is far smaller", file=path)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(f"not UTF-8 text (byte {exc.start})", file=path) from None


def load_yaml_file(path: str) -> Node:
    return load_yaml_text(read_text_file(path), str(path))
