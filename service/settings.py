"""Service settings: where the KB lives and which token guards writes.

Resolution order for each: the explicit argument, then the environment (``TASKKB_KB``,
``TASKKB_TOKEN``, ``TASKKB_ONTOLOGY``), then the default (``$XDG_DATA_HOME/taskkb/kb.sqlite3``
for the CLI; a private temporary KB for ``create_app(kb_path=None)``).
"""

from __future__ import annotations

import os
from pathlib import Path


def default_kb_path() -> Path:
    """Where the CLI keeps its KB unless told otherwise."""
    env = os.environ.get("TASKKB_KB")
    if env:
        return Path(env).expanduser()
    base = Path(os.environ.get("XDG_DATA_HOME") or Path.home() / ".local" / "share")
    return base / "taskkb" / "kb.sqlite3"


def env_token() -> str | None:
    return os.environ.get("TASKKB_TOKEN") or None


def env_ontology() -> str | None:
    return os.environ.get("TASKKB_ONTOLOGY") or None
