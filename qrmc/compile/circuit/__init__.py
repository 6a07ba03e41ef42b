"""The oracle IR, one module per gate family (R init, M sample, C coin, S shift, P path), and lowering."""

from .ir import Oracle
from .lower import lower
from .assemble import assemble

__all__ = ["Oracle", "assemble", "lower"]
