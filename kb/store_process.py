"""A store process: ``oxigraph serve`` holding a KB directory, on loopback.

pyoxigraph cannot stop a query once it runs, and a second process must not open a store that
another one writes. So the HTTP service does not keep its store in its own process: it starts
an Oxigraph server over the KB directory (:func:`serve_directory`), reaches it as a SPARQL
server (:class:`kb.remote.ServerBackend`), and the server's ``--timeout-s`` stops a runaway
query and frees its CPU. The server writes nothing a client has not had acknowledged, so a
restart loses no acknowledged write (RocksDB's log).

The directory's holder file names the server's URL, so any other ``taskkb`` command or
``KnowledgeBase.open(path)`` on the same directory goes through it while it runs. The server
dies with the process that started it (Linux ``PR_SET_PDEATHSIG``), so a killed service does
not leave the directory locked.

:class:`OxigraphServer` is also what the fleet demo, the remote-backend tests and the
benchmarks start: a real server, in memory or on a directory.
"""

from __future__ import annotations

import ctypes
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx

from ontology.errors import KBFileError


def oxigraph_binary() -> str | None:
    """The ``oxigraph`` executable installed beside this Python, else the one on PATH."""
    here = Path(sys.executable).parent / "oxigraph"
    return str(here) if here.exists() else shutil.which("oxigraph")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _die_with_parent() -> None:  # runs in the child between fork and exec
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except OSError:
        pass


class OxigraphServer:
    """``with OxigraphServer() as server: KnowledgeBase.open(server.url)``.

    Started without ``--union-default-graph`` (taskkb asks for the union per request, so
    ``FROM``, ``WITH`` and ``USING`` keep their meaning); ``union_default_graph=True`` starts
    one the old way, which :meth:`kb.KnowledgeBase.open` refuses with the reason.
    """

    def __init__(self, location: Path | None = None, port: int | None = None,
                 timeout_s: float = 20, union_default_graph: bool = False) -> None:
        self.location, self.port, self.timeout_s = location, port or free_port(), timeout_s
        self.union_default_graph = union_default_graph
        self.url = f"http://127.0.0.1:{self.port}"
        self.proc: subprocess.Popen | None = None

    def start(self) -> OxigraphServer:
        binary = oxigraph_binary()
        if binary is None:
            raise KBFileError("the oxigraph server is not installed (pip install oxigraph)")
        cmd = [binary, "serve", "--bind", f"127.0.0.1:{self.port}",
               "--timeout-s", str(int(max(1, round(self.timeout_s))))]
        if self.union_default_graph:
            cmd.append("--union-default-graph")
        if self.location is not None:
            cmd += ["--location", str(self.location)]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                     preexec_fn=_die_with_parent)
        deadline = time.monotonic() + 30
        # plain HTTP on loopback: no CA bundle to load (0.05-0.15 s of CPU per client)
        with httpx.Client(timeout=1, verify=False) as http:
            while time.monotonic() < deadline:
                if self.proc.poll() is not None:
                    err = self.proc.stderr.read().decode(errors="replace")
                    self.proc = None
                    raise KBFileError(f"the store server did not start: {err.strip()[:300]}")
                try:
                    http.get(self.url + "/query", params={"query": "ASK {}"})
                    return self
                except httpx.HTTPError:
                    time.sleep(0.02)
        self.stop()
        raise KBFileError(f"the store server did not start on {self.url}")

    def stop(self, kill: bool = False) -> None:
        if self.proc is not None and self.proc.poll() is None:
            (self.proc.kill if kill else self.proc.terminate)()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(10)
        if self.proc is not None and self.proc.stderr:
            self.proc.stderr.close()
        self.proc = None

    def clear(self) -> None:
        """Drop every graph (a fresh KB for the next test)."""
        httpx.post(self.url + "/update", content=b"DROP ALL",
                   headers={"Content-Type": "application/sparql-update"}, timeout=10,
                   verify=False)

    def __enter__(self) -> OxigraphServer:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()


class DirectoryServer(OxigraphServer):
    """An Oxigraph server holding one KB directory, named in the directory's holder file."""

    def __init__(self, path: Path, timeout_s: float) -> None:
        super().__init__(location=path, timeout_s=timeout_s)
        self.path = path

    def start(self) -> DirectoryServer:
        from kb import embedded
        super().start()
        embedded.write_holder(self.path, url=self.url, pid=self.proc.pid)
        return self

    def stop(self, kill: bool = False) -> None:
        from kb import embedded
        pid = self.proc.pid if self.proc is not None else None
        super().stop(kill)
        if pid is not None:
            embedded.remove_holder(self.path, pid)


#: how long a store process waits for a ``taskkb`` command that has the directory open (not
#: a service: those keep it) to let go of it, before naming it as the holder (s)
LOCK_WAIT = 15.0


def serve_directory(path: Path, timeout_s: float = 10.0) -> DirectoryServer:
    """Start a store process on the KB directory ``path`` (made a KB first if it is new);
    KBFileError with the holder's name when another process holds it. A command that has
    the directory open for a moment (``taskkb sparql``, an import) is waited for, up to
    :data:`LOCK_WAIT` seconds; a service holding it is named at once."""
    from kb import embedded
    embedded.check_location(path)
    deadline = time.monotonic() + LOCK_WAIT
    while True:
        holder = embedded.read_holder(path) if path.exists() else None
        if holder and embedded.pid_alive(holder.get("pid")):
            parent = holder.get("parent")
            if holder.get("url") and parent not in (None, holder.get("pid")) \
                    and not embedded.pid_alive(parent):
                _end_orphan(holder["pid"])  # the service it served was killed: ending too
            if embedded.pid_alive(holder.get("pid")):
                if holder.get("url") or time.monotonic() > deadline:
                    raise KBFileError(embedded.held_message(path, holder))
                time.sleep(0.1)
                continue
        try:
            return DirectoryServer(path, timeout_s).start()
        except KBFileError as exc:
            # taken between the look and the start (its holder file may not be written yet)
            if "lock" not in str(exc).lower():
                raise
            if time.monotonic() > deadline:
                holder = embedded.read_holder(path)
                if holder and embedded.pid_alive(holder.get("pid")):
                    raise KBFileError(embedded.held_message(path, holder)) from None
                raise
            time.sleep(0.1)


def _end_orphan(pid: int, wait: float = 15.0) -> None:
    """Stop a store process whose service died (it got SIGTERM with its parent, and may still
    be flushing): ask again, then wait for it to let go of the directory."""
    import os
    from kb import embedded
    try:
        os.kill(pid, signal.SIGTERM)
    except ProcessLookupError:
        return
    deadline = time.monotonic() + wait
    while time.monotonic() < deadline and embedded.pid_alive(pid):
        time.sleep(0.05)
