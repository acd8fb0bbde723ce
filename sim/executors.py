"""The activity repertoire at run time: from a label to an executable :class:`Activity`.

Seed 000 section III: the Activity Repertoire maps natural-language labels to activities of
every kind, and they all run through one interface. Two registries make that open:

* **kinds** -- ``register(kind, factory)`` maps a stored structure's kind (``"task"``,
  ``"todolist"``, ``"taskmap"``, ``"network"``, ``"graph"``) to a factory
  ``factory(structure, params, resolve) -> Activity``. ``structure`` is the dataclass
  ``kb.load`` returned, ``params`` the caller's parameters (a task item's), and ``resolve`` a
  :class:`Resolver` -- call ``resolve(label, params)`` to build a sub-activity by label (it
  raises :class:`NotFoundError` for an unknown label). ``sim/task_executor.py`` registers
  ``task`` and ``todolist``; the task-map and behavior-network executors register theirs the
  same way, at import time of their own ``sim/`` module;
* **behaviors** -- ``register_behavior(class_name, factory)`` maps a subclass of
  ``tk:Behavior`` in the TBox (``Goto``, ``Say``, ...) to ``factory(label, params) ->
  Activity``. A label is a behavior's when it is the ``rdfs:label`` (or the name) of such a
  class in the KB (``kb.classes()``), so a behavior added to the TBox with an executor
  registered for it becomes callable by its label without code here changing.

Every module of the ``sim`` package is imported the first time a label is resolved, so a
module that registers at import time is always found. :func:`resolve` looks a label up as a
primitive behavior first, then as a stored activity (``kb.load``).
"""

from __future__ import annotations

import importlib
import pkgutil
import threading
import warnings
from typing import Any, Callable

from kb.structures import normalize_label
from ontology.errors import NotFoundError
from sim.activity import Activity

KindFactory = Callable[[Any, dict, "Resolver"], Activity]
BehaviorFactory = Callable[[str, dict], Activity]

_KINDS: dict[str, KindFactory] = {}
_BEHAVIORS: dict[str, BehaviorFactory] = {}
_loaded = False
_load_lock = threading.RLock()

#: the labels of the built-in behaviors when no KB is at hand (the TBox's rdfs:labels)
DEFAULT_LABELS = {"go to": "Goto", "say": "Say", "ask": "Ask", "follow": "Follow",
                  "check": "StateChecker"}


def register(kind: str, factory: KindFactory) -> None:
    """Make stored structures of ``kind`` executable through ``factory``."""
    _KINDS[kind] = factory


def register_behavior(class_name: str, factory: BehaviorFactory) -> None:
    """Make the TBox behavior class ``class_name`` executable through ``factory``."""
    _BEHAVIORS[class_name] = factory


def kinds() -> list[str]:
    _load()
    return sorted(_KINDS)


def behaviors() -> list[str]:
    _load()
    return sorted(_BEHAVIORS)


def _load() -> None:
    global _loaded
    if _loaded:
        return
    with _load_lock:  # concurrent first runs (two POST /run at once) wait for one import
        if _loaded:
            return
        import sim
        for info in pkgutil.iter_modules(sim.__path__):
            if not info.ispkg and info.name != "executors":
                try:
                    importlib.import_module(f"sim.{info.name}")
                except Exception as exc:  # one broken module must not take all runs down
                    warnings.warn(f"sim.{info.name} could not be imported: {exc!r}")
        _loaded = True


def _builtin_behaviors() -> None:
    from sim import behaviors as b
    for name, cls in (("Goto", b.Goto), ("Say", b.Say), ("Ask", b.Ask), ("Follow", b.Follow),
                      ("StateChecker", b.StateChecker)):
        _BEHAVIORS.setdefault(name, cls)


def behavior_labels(kb) -> dict[str, str]:
    """Normalised label (and class name) -> class name, for every ``tk:Behavior`` subclass."""
    if kb is None:
        return dict(DEFAULT_LABELS)
    classes = kb.classes()
    below: dict[str, bool] = {}

    def is_behavior(name: str, seen: frozenset = frozenset()) -> bool:
        if name in below:
            return below[name]
        info = classes.get(name)
        result = False
        if info is not None and name not in seen:
            result = any(par == "Behavior" or is_behavior(par, seen | {name})
                         for par in info.parents)
        below[name] = result
        return result

    out = {}
    for name, info in classes.items():
        if is_behavior(name):
            out[normalize_label(name)] = name
            if info.label:
                out[normalize_label(info.label)] = name
    return out


class Resolver:
    """Builds activities by label against one KB (None: only the built-in behaviors)."""

    def __init__(self, kb=None) -> None:
        _load()
        _builtin_behaviors()
        self.kb = kb
        self._labels = behavior_labels(kb)

    def behavior_class(self, label: str) -> str | None:
        return self._labels.get(normalize_label(label))

    def __call__(self, label: str, params: dict | None = None) -> Activity:
        params = dict(params or {})
        cls = self.behavior_class(label)
        if cls is not None:
            factory = _BEHAVIORS.get(cls)
            if factory is None:
                raise NotFoundError(f"activity {label!r} is the behavior {cls}, which this "
                                    f"robot has no executor for (it has: "
                                    f"{', '.join(sorted(_BEHAVIORS))})")
            return factory(label, params)
        if self.kb is None:
            raise NotFoundError(f"no activity with label {label!r}")
        try:
            structure = self.kb.load(label)
        except NotFoundError:
            raise NotFoundError(f"no activity with label {label!r} (neither a behavior nor a "
                                "stored activity)") from None
        return self.build(structure, params)

    def build(self, structure, params: dict | None = None) -> Activity:
        """The activity for a structure at hand (not necessarily stored)."""
        factory = _KINDS.get(structure.kind)
        if factory is None:
            raise NotFoundError(f"activity {structure.label!r} is a {structure.kind}, which "
                                f"this robot cannot execute yet (it runs: "
                                f"{', '.join(sorted(_KINDS))})")
        return factory(structure, dict(params or {}), self)

    def exists(self, label: str) -> bool:
        if self.behavior_class(label) is not None:
            return True
        return self.kb is not None and self.kb.exists(label)


def resolve(kb, label: str, params: dict | None = None) -> Activity:
    """The activity for ``label`` -- a primitive behavior or a stored activity of any kind."""
    return Resolver(kb)(label, params)
