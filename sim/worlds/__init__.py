"""The built-in worlds, one module each, found by name.

A module ``sim/worlds/<name>.py`` that defines ``SCENARIO`` (a dict in the SCENARIO shape of
DESIGN.md, without ``"world"``) is the built-in world ``<name>``: adding ``kitchen.py``,
``arena.py`` or ``sorting.py`` adds that world, with no registry to edit. A module may define
``scenario()`` returning the dict instead, when it is easier to compute.
"""

from __future__ import annotations

import copy
import importlib
import pkgutil

from ontology.errors import ValidationError


def room(x0: float, y0: float, x1: float, y1: float) -> list[dict]:
    """The four walls of a rectangular room, counter-clockwise from the lower-left corner, as
    SCENARIO obstacles."""
    corners = [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
    return [{"from": a, "to": b} for a, b in zip(corners, corners[1:] + corners[:1])]


def names() -> list[str]:
    """The built-in worlds' names, sorted."""
    return sorted(info.name for info in pkgutil.iter_modules(__path__)
                  if not info.name.startswith("_"))


def get(name: str, where: str = "world") -> dict:
    """A fresh copy of built-in world ``name``'s SCENARIO dict (ValidationError if unknown)."""
    key = name.strip().casefold() if isinstance(name, str) else name
    if key not in names():
        raise ValidationError(f"{where}: {name!r} is not a built-in world (built-in: "
                              f"{', '.join(names())})")
    module = importlib.import_module(f"{__name__}.{key}")
    data = module.scenario() if hasattr(module, "scenario") else module.SCENARIO
    return copy.deepcopy(data)
