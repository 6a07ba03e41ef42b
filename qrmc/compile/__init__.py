"""The compile side: scene file -> walk -> oracle IR -> passes -> QASM files.  Never imported by qrmc.run."""

__all__: list[str] = []
