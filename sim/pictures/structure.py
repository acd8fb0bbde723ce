"""Any stored structure as a picture, by its kind: the one entry point the service and the demo
use for ``GET /pictures/...`` and the report.

Task graphs go to :mod:`sim.pictures.task_graph`, behavior networks to
:mod:`sim.pictures.network`, tasks, todolists and task maps to :mod:`sim.pictures.task`.
"""

from __future__ import annotations

from pathlib import Path

from sim.pictures import write_picture


def structure_bytes(structure, fmt: str = "svg", highlight: list[str] | None = None) -> bytes:
    """``structure`` (a :mod:`kb.structures` dataclass) drawn as SVG or PNG bytes."""
    if structure.kind == "graph":
        from sim.pictures.task_graph import task_graph_bytes
        return task_graph_bytes(structure, fmt, highlight)
    if structure.kind == "network":
        from sim.pictures.network import network_bytes
        return network_bytes(structure, fmt)
    from sim.pictures.task import flow_bytes
    return flow_bytes(structure, fmt)


def structure_picture(structure, path: str | Path, highlight: list[str] | None = None) -> Path:
    """Write the picture of ``structure`` to ``path`` (``.svg`` or ``.png``)."""
    return write_picture(path, lambda fmt: structure_bytes(structure, fmt, highlight))
