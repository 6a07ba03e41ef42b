"""Images and the one-command render driver."""

__all__: list[str] = []
