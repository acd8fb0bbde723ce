"""Finding the modules a capability adds: routers in ``service/routes/``, demo scenarios in
``service/scenarios/``. A module counts when it has the named attribute; modules come in name
order, so a numeric prefix (``10_lab``) orders the demo."""

from __future__ import annotations

import importlib
import pkgutil
from types import ModuleType


def modules_with(package: ModuleType, attribute: str) -> list[ModuleType]:
    """Every module of ``package`` that defines ``attribute``, in name order."""
    out = []
    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{package.__name__}.{info.name}")
        if hasattr(module, attribute):
            out.append(module)
    return out
