"""Finding the modules a capability adds: routers in ``service/routes/``, demo scenarios in
``service/scenarios/``. A module counts when it has the named attribute; modules come in name
order (a numeric prefix such as ``10_lab`` orders the demo), except that a module may set
``ORDER`` (default 50) to come earlier: a router whose paths are more specific than another's
catch-all ``{label:path}`` must be matched first."""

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
    return sorted(out, key=lambda m: getattr(m, "ORDER", 50))  # stable: name order within
