"""Click parameter types for the CLI's numeric options: refused before any work, naming the option."""

from __future__ import annotations

import math

import click

__all__ = ["OPEN_UNIT", "POSITIVE_INT", "NON_NEGATIVE_INT", "OpenUnitFloat"]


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


OPEN_UNIT = OpenUnitFloat()
POSITIVE_INT = click.IntRange(min=1)
NON_NEGATIVE_INT = click.IntRange(min=0)
