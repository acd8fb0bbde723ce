"""Service settings: where the KB lives and which token guards writes.

Resolution order for each: the explicit argument, then the environment (``TASKKB_KB``,
``TASKKB_TOKEN``, ``TASKKB_ONTOLOGY``), then the default (``$XDG_DATA_HOME/taskkb/kb``, a directory
for the CLI; a private temporary KB for ``create_app(kb_path=None)``).
"""

from __future__ import annotations

import os
from pathlib import Path


def is_url(location) -> bool:
    """Whether a KB location names a SPARQL server (the remote backend) rather than a file."""
    return isinstance(location, str) and location.startswith(("http://", "https://"))


def kb_location(value: str | None) -> Path | str:
    """A ``--kb`` value (or None) as what ``KnowledgeBase.open`` takes: a URL stays a string."""
    if value is None:
        return default_kb_path()
    return value if is_url(value) else Path(value).expanduser()


def token_file(location: Path | str) -> Path:
    """Where ``taskkb serve`` keeps the generated token: beside a KB file, or for a remote KB
    (no "beside") in ``$XDG_CONFIG_HOME/taskkb/`` under the server's host and port."""
    if not is_url(location):
        return location.with_name(location.name + ".token")
    from urllib.parse import urlsplit
    base = Path(os.environ.get("XDG_CONFIG_HOME") or Path.home() / ".config") / "taskkb"
    base.mkdir(parents=True, exist_ok=True)
    parts = urlsplit(location)
    name = (parts.netloc + parts.path).strip("/").replace("/", "_").replace(":", "_")
    return base / f"{name}.token"


def default_kb_path() -> Path | str:
    """Where the CLI keeps its KB unless told otherwise (``$TASKKB_KB`` may be a URL)."""
    env = os.environ.get("TASKKB_KB")
    if env:
        return env if is_url(env) else Path(env).expanduser()
    base = Path(os.environ.get("XDG_DATA_HOME") or Path.home() / ".local" / "share")
    return base / "taskkb" / "kb"


def sparql_timeout(value: float | None = None) -> float:
    """Seconds a SPARQL query may run: ``value``, else ``$TASKKB_SPARQL_TIMEOUT``, else 10."""
    if value is not None:
        return float(value)
    env = os.environ.get("TASKKB_SPARQL_TIMEOUT")
    try:
        return float(env) if env and float(env) > 0 else 10.0
    except ValueError:
        return 10.0


def env_token() -> str | None:
    return os.environ.get("TASKKB_TOKEN") or None


def env_ontology() -> str | None:
    return os.environ.get("TASKKB_ONTOLOGY") or None
