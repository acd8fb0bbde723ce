"""The Oxigraph server the remote-backend tests start: :mod:`service.oxigraph_server`."""

from service.oxigraph_server import OxigraphServer, free_port, oxigraph_binary  # noqa: F401
