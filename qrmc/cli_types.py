"""Click parameter types for the CLI's numeric options: refused before any work, naming the option."""

from __future__ import annotations

import math

import click

__all__ = ["OPEN_UNIT", "POSITIVE_INT", "NON_NEGATIVE_INT", "OpenUnitFloat", "KEY_VALUE", "KeyValue"]


class OpenUnitFloat(click.ParamType):
    """A finite float strictly between 0 and 1 (click.FloatRange lets NaN through)."""

    name = "float in (0, 1)"

    def convert(self, value, param, ctx):
        if isinstance(value, float):
            x = value
        else:
            try:
                x = float(value)
            except (TypeError, ValueError):
                self.fail(f"{value!r} is not a number", param, ctx)
        if not math.isfinite(x) or not 0.0 < x < 1.0:
            self.fail(f"{value!r} is not strictly between 0 and 1", param, ctx)
        return x


class KeyValue(click.ParamType):
    """KEY=VALUE, VALUE read as an int, a finite float, null/none, true/false, or else a string."""

    name = "key=value"

    def convert(self, value, param, ctx):
        if isinstance(value, tuple):
            return value
        key, sep, text = str(value).partition("=")
        key = key.strip()
        if not sep or not key.isidentifier():
            self.fail(f"{value!r} is not KEY=VALUE with KEY a name (e.g. shots=4)", param, ctx)
        text = text.strip()
        low = text.lower()
        if low in ("null", "none"):
            return key, None
        if low in ("true", "false"):
            return key, low == "true"
        try:
            return key, int(text)
        except ValueError:
            pass
        try:
            x = float(text)
        except ValueError:
            return key, text
        if not math.isfinite(x):
            self.fail(f"{value!r}: the value must be finite", param, ctx)
        return key, x


OPEN_UNIT = OpenUnitFloat()
KEY_VALUE = KeyValue()
POSITIVE_INT = click.IntRange(min=1)
NON_NEGATIVE_INT = click.IntRange(min=0)
