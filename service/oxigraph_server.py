"""A local Oxigraph SPARQL 1.1 server on loopback: :mod:`kb.store_process` (where it lives,
since the store's engine is the store's business); kept here for the demo's fleet scenario
and the tests that import it by this name."""

from kb.store_process import OxigraphServer, free_port, oxigraph_binary  # noqa: F401
