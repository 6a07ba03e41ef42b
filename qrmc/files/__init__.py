"""The contract between the halves: manifest schema and reader, JSON documents, atomic writes."""

__all__: list[str] = []
