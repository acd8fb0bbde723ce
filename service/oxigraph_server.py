"""A local Oxigraph SPARQL 1.1 server (the ``oxigraph`` package's ``oxigraph serve``) on loopback.

What the fleet demo, the remote-backend tests and the benchmarks start: a real server as a
subprocess, in memory or on a directory, with the union default graph the remote backend needs
(``kb/remote.py``). In production the server is whatever the lab runs; this only saves typing
``oxigraph serve --location DIR --union-default-graph``.
"""

from __future__ import annotations

import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx


def oxigraph_binary() -> str | None:
    """The ``oxigraph`` executable installed beside this Python, else the one on PATH."""
    here = Path(sys.executable).parent / "oxigraph"
    return str(here) if here.exists() else shutil.which("oxigraph")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class OxigraphServer:
    """``with OxigraphServer() as server: KnowledgeBase.open(server.url)``."""

    def __init__(self, location: Path | None = None, port: int | None = None,
                 timeout_s: float = 20, union_default_graph: bool = True) -> None:
        self.location, self.port, self.timeout_s = location, port or free_port(), timeout_s
        self.union_default_graph = union_default_graph
        self.url = f"http://127.0.0.1:{self.port}"
        self.proc: subprocess.Popen | None = None

    def start(self) -> OxigraphServer:
        binary = oxigraph_binary()
        if binary is None:
            raise RuntimeError("the oxigraph server is not installed (pip install oxigraph)")
        cmd = [binary, "serve", "--bind", f"127.0.0.1:{self.port}",
               "--timeout-s", str(self.timeout_s)]
        if self.union_default_graph:
            cmd.append("--union-default-graph")
        if self.location is not None:
            cmd += ["--location", str(self.location)]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        deadline = time.monotonic() + 15
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"oxigraph exited: {self.proc.stderr.read().decode()[:500]}")
            try:
                httpx.get(self.url + "/query", params={"query": "ASK {}"}, timeout=1)
                return self
            except httpx.HTTPError:
                time.sleep(0.05)
        self.stop()
        raise RuntimeError(f"oxigraph did not start on {self.url}")

    def stop(self, kill: bool = False) -> None:
        if self.proc is not None and self.proc.poll() is None:
            (self.proc.kill if kill else self.proc.terminate)()
            self.proc.wait(10)
        if self.proc is not None and self.proc.stderr:
            self.proc.stderr.close()
        self.proc = None

    def clear(self) -> None:
        """Drop every graph (a fresh KB for the next test)."""
        httpx.post(self.url + "/update", content=b"DROP ALL",
                   headers={"Content-Type": "application/sparql-update"}, timeout=10)

    def __enter__(self) -> OxigraphServer:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()
