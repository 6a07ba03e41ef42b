"""YAML values that remember their file, field path and line, so every error can name all three."""

from __future__ import annotations

import math
from dataclasses import dataclass

import yaml

from qrmc.errors import InputError

__all__ = ["Node", "load_yaml_file", "load_yaml_text"]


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
        return InputError(message, file=self.file, field=self.path or None, line=self.line)

    # --- kinds -------------------------------------------------------------------------------
    def is_map(self) -> bool:
        return isinstance(self.raw, yaml.MappingNode)

    def is_list(self) -> bool:
        return isinstance(self.raw, yaml.SequenceNode)

    def is_scalar(self) -> bool:
        return isinstance(self.raw, yaml.ScalarNode)

    def _child(self, raw: yaml.Node, key: str) -> Node:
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
                raise Node(k, self.file, self.path).error(f"duplicate key '{key}'")
            if allowed is not None and key not in allowed:
                raise Node(k, self.file, self._child(k, key).path).error(
                    f"unknown key '{key}'; expected one of: {', '.join(sorted(allowed))}")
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
        return yaml.safe_load(yaml.serialize(self.raw))

    def string(self) -> str:
        v = self.value()
        if not isinstance(v, str):
            raise self.error(f"expected text, got {v!r}")
        return v

    def integer(self, minimum: int | None = None) -> int:
        v = self.value()
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.error(f"expected a whole number, got {v!r}")
        if minimum is not None and v < minimum:
            raise self.error(f"expected a whole number >= {minimum}, got {v}")
        return v

    def number(self) -> float:
        v = self.value()
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.error(f"expected a number, got {v!r}")
        if not math.isfinite(v):
            raise self.error(f"expected a finite number, got {v!r}")
        return float(v)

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
        return repr(yaml.safe_load(yaml.serialize(self.raw)))


def load_yaml_text(text: str, file: str) -> Node:
    try:
        raw = yaml.compose(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(exc, "problem", None) or str(exc)
        raise InputError(f"not valid YAML: {problem}", file=file, line=line) from None
    if raw is None:
        raise InputError("the file is empty; expected a YAML mapping", file=file)
    return Node(raw, file, "")


def load_yaml_file(path: str) -> Node:
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read file: {exc.strerror if isinstance(exc, OSError) else exc}",
                         file=str(path)) from None
    return load_yaml_text(text, str(path))
