"""``taskkb serve`` as a user runs it: a real process on a free loopback port (issue 6 part 2).

:func:`serving` is shared with ``test_sparql_endpoint.py``: it starts the process, waits for
``GET /health``, and stops it (terminate, then kill) however the test ends.
"""

from __future__ import annotations

import os
import socket
import stat
import subprocess
import sys
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import httpx
import pytest

from tests.service.test_cli import assert_one_line_failure, taskkb

STARTUP_LIMIT = 120.0  # seconds; imports and opening the KB take a few on a loaded machine
UPDATE = 'INSERT DATA { kb:kevin a tk:Person ; rdfs:label "Kevin" }'


@dataclass
class Server:
    url: str
    proc: subprocess.Popen
    log: Path

    def output(self) -> str:
        return self.log.read_text(errors="replace")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextmanager
def serving(kb_path: Path | str, *args: str, env: dict | None = None,
            log_dir: Path | None = None):
    """Run ``taskkb serve --kb KB --port FREE ARGS...`` until the block ends (``kb_path`` may
    be a SPARQL server's URL; the log then goes to ``log_dir``)."""
    port = free_port()
    log = (log_dir or Path(kb_path).parent) / f"serve-{port}.log"
    environ = {k: v for k, v in os.environ.items() if k != "TASKKB_TOKEN"}
    environ.update(env or {})
    with open(log, "wb") as fh:
        proc = subprocess.Popen([sys.executable, "-m", "service.cli", "serve", "--kb",
                                 str(kb_path), "--port", str(port), *args],
                                stdout=fh, stderr=subprocess.STDOUT, env=environ)
    server = Server(f"http://127.0.0.1:{port}", proc, log)
    try:
        deadline = time.monotonic() + STARTUP_LIMIT
        while True:
            if proc.poll() is not None:
                pytest.fail(f"taskkb serve exited with {proc.returncode}: {server.output()}")
            try:
                if httpx.get(server.url + "/health", timeout=2).status_code == 200:
                    break
            except httpx.TransportError:
                pass
            if time.monotonic() > deadline:
                pytest.fail(f"taskkb serve did not answer /health: {server.output()}")
            try:
                proc.wait(timeout=0.1)  # returns at once if the process dies
            except subprocess.TimeoutExpired:
                pass
        yield server
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def _listening_addresses(port: int) -> set[str]:
    """Local addresses of listening TCP sockets on ``port`` (Linux /proc/net/tcp)."""
    out = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            local, state = line.split()[1], line.split()[3]
            addr, _, hexport = local.partition(":")
            if state == "0A" and int(hexport, 16) == port:
                out.add(addr)
    return out


def _update(url: str, token: str | None) -> httpx.Response:
    headers = {"Content-Type": "application/sparql-update"}
    if token:
        headers["Authorization"] = f"Bearer {token}"
    return httpx.post(url + "/sparql", content=UPDATE, headers=headers, timeout=30)


def test_serve_generates_a_token_once_stores_it_beside_the_kb_and_guards_writes(tmp_path):
    kb_path = tmp_path / "kb.sqlite3"
    token_file = tmp_path / "kb.sqlite3.token"
    with serving(kb_path) as server:
        assert server.proc.poll() is None
        token = token_file.read_text().strip()
        assert len(token) >= 24
        assert stat.S_IMODE(token_file.stat().st_mode) == 0o600
        first = server.output()
        assert f"generated a write token (stored in {token_file}): {token}" in first
        port = int(server.url.rsplit(":", 1)[1])
        assert _listening_addresses(port) == {"0100007F"}  # 127.0.0.1 only, by default
        assert httpx.get(server.url + "/health").json() == {"status": "ok"}
        r = _update(server.url, None)
        assert r.status_code == 401 and "Bearer" in r.json()["detail"]
        assert _update(server.url, "not-the-token").status_code == 401
        assert _update(server.url, token).status_code == 204
    with serving(kb_path) as server:  # the second start reuses the stored token, silently
        assert token not in server.output() and "generated" not in server.output()
        assert token_file.read_text().strip() == token
        assert _update(server.url, token).status_code == 204
        r = httpx.get(server.url + "/sparql",
                      params={"query": "ASK { kb:kevin rdfs:label 'Kevin' }"})
        assert r.json() == {"head": {}, "boolean": True}


def test_serve_takes_the_token_from_the_environment_and_the_option(tmp_path):
    kb_path = tmp_path / "kb.sqlite3"
    with serving(kb_path, env={"TASKKB_TOKEN": "from-env"}) as server:
        assert _update(server.url, "from-env").status_code == 204
        assert _update(server.url, "other").status_code == 401
    assert not (tmp_path / "kb.sqlite3.token").exists()
    with serving(kb_path, "--token", "from-option", env={"TASKKB_TOKEN": "from-env"}) as server:
        assert _update(server.url, "from-option").status_code == 204
        assert _update(server.url, "from-env").status_code == 401
        doc = httpx.get(server.url + "/openapi.json").json()
        assert "/sparql" in doc["paths"] and "/health" in doc["paths"]
        assert httpx.get(server.url + "/docs").status_code == 200


def test_serve_refuses_bad_options_with_one_line(tmp_path):
    kb_path = tmp_path / "kb.sqlite3"
    assert_one_line_failure(taskkb("serve", "--kb", str(kb_path), "--port", "70000"))
    r = taskkb("serve", "--kb", str(tmp_path / "missing" / "kb.sqlite3"), "--port", "0")
    assert_one_line_failure(r)
    assert "does not exist" in r.stderr
    assert_one_line_failure(taskkb("serve", "--kb", str(kb_path), "--sparql-timeout", "0"))
    (tmp_path / "kb.sqlite3.token").write_text("\n")
    r = taskkb("serve", "--kb", str(kb_path), "--port", "0")
    assert_one_line_failure(r)
    assert "empty" in r.stderr
    assert not kb_path.exists()  # nothing was created by a refused start
