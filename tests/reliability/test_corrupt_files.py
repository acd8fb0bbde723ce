"""Corrupt KB files and broken ontology files given to the real command line (issue 7).

For every bad file, ``taskkb serve --kb BAD`` and ``taskkb sparql QUERY --kb BAD`` (and the
same with ``--ontology BAD`` over a good KB) must exit non-zero with one line on stderr that
names the file, print no traceback, leave the file byte for byte as it was, and leave nothing
new beside it (no token file; SQLite's empty WAL sidecars are tolerated, see ``_listing``). The commands run as a user runs them, a few at a
time in parallel to stay inside the suite's time budget.
"""

from __future__ import annotations

import hashlib
import random
import sqlite3
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from kb import KnowledgeBase, examples
from tests.conftest import FIXTURES, file_digest
from tests.reliability.conftest import free_port

COMMAND_LIMIT = 120  # seconds; a command that does not fail in time is a failure too


def _random_bytes(path: Path) -> None:
    path.write_bytes(random.Random(7).randbytes(8192))


def _sqlite_header_then_garbage(path: Path) -> None:
    path.write_bytes(b"SQLite format 3\x00" + random.Random(8).randbytes(8192))


def _truncated(path: Path) -> None:
    """A KB directory whose store manifest was cut short (a disk that lost a write)."""
    with KnowledgeBase.open(path) as kb:
        kb.save(examples.patrol_the_lab())
        kb.save(examples.set_the_table())
    manifest = next(path.glob("MANIFEST-*"))
    manifest.write_bytes(manifest.read_bytes()[:20])


def _foreign_sqlite(path: Path) -> None:
    con = sqlite3.connect(path)
    con.execute("CREATE TABLE orders (id INTEGER PRIMARY KEY, item TEXT)")
    con.executemany("INSERT INTO orders (item) VALUES (?)", [("bowl",), ("glass",)])
    con.commit()
    con.close()


BAD_KBS = {"random bytes": _random_bytes, "SQLite header, garbage body": _sqlite_header_then_garbage,
           "truncated KB": _truncated, "foreign SQLite": _foreign_sqlite}
BAD_ONTOLOGIES = ["malformed.owl", "malformed.ttl", "inconsistent.owl"]


def _listing(folder: Path) -> list[str]:
    """The folder's files, leaving out SQLite's own empty WAL sidecars: the read-only check
    of a WAL-mode file (``kb/store.py`` ``_check_kb_file``) makes an empty ``-wal`` and a
    ``-shm`` index that SQLite leaves behind; they hold nothing and change nothing."""
    out = []
    for p in folder.iterdir():
        if p.name.endswith("-shm") or (p.name.endswith("-wal") and p.stat().st_size == 0):
            continue
        out.append(p.name)
    return sorted(out)


def _digest(path: Path) -> str:
    """A file's bytes, or a KB directory's store files (RocksDB's own LOG and LOCK files,
    which any attempt to open the store rewrites, left out)."""
    if path.is_dir():
        h = hashlib.sha256()
        for p in sorted(path.iterdir()):
            if p.name.startswith(("LOG", "LOCK")):
                continue
            h.update(p.name.encode() + b"\0" + p.read_bytes())
        return h.hexdigest()
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _run(args: list[str]) -> subprocess.CompletedProcess:
    proc = subprocess.Popen([sys.executable, "-m", "service.cli", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        out, err = proc.communicate(timeout=COMMAND_LIMIT)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        pytest.fail(f"taskkb {' '.join(args)} was still running after {COMMAND_LIMIT} s: "
                    f"{err[-500:]}")
    return subprocess.CompletedProcess(args, proc.returncode, out, err)


def _commands(kb: Path, *extra: str) -> list[list[str]]:
    return [["serve", "--kb", str(kb), "--port", str(free_port()), "--token", "t", *extra],
            ["sparql", "ASK { ?s ?p ?o }", "--kb", str(kb), *extra]]


def _assert_refused(r: subprocess.CompletedProcess, name: str) -> None:
    cmd = " ".join(r.args[:1])
    assert r.returncode != 0, f"{cmd} accepted {name}: {r.stdout[-300:]} {r.stderr[-300:]}"
    assert "Traceback" not in r.stderr + r.stdout, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, f"{cmd}: {r.stderr}"
    assert name in lines[0], f"{cmd}: {lines[0]!r} does not name {name}"


def test_corrupt_kb_files_are_refused_and_left_untouched(tmp_path):
    cases = []
    for n, (what, make) in enumerate(BAD_KBS.items()):
        folder = tmp_path / f"case{n}"
        folder.mkdir()
        bad = folder / f"bad-{n}.sqlite3"
        make(bad)
        cases.append((what, bad, _digest(bad), _listing(folder)))
    jobs = [(what, bad, cmd) for what, bad, *_ in cases for cmd in _commands(bad)]
    with ThreadPoolExecutor(max_workers=3) as pool:
        results = list(pool.map(lambda job: _run(job[2]), jobs))
    for (what, bad, cmd), r in zip(jobs, results):
        _assert_refused(r, bad.name)
    for what, bad, digest, listing in cases:
        assert _digest(bad) == digest, f"{what}: the file was changed"
        assert _listing(bad.parent) == listing, \
            f"{what}: files appeared beside it"
    print(f"\nreliability/files: {len(cases)} corrupt KB files x {len(jobs) // len(cases)} "
          f"commands = {len(jobs)} refused with one line naming the file, all left untouched")


def test_broken_ontology_files_are_refused_and_nothing_is_touched(tmp_path):
    kb_path = tmp_path / "kb.sqlite3"
    with KnowledgeBase.open(kb_path) as kb:
        kb.save(examples.sound_the_alert())
    kb_digest = file_digest(kb_path)  # what the KB holds (opening rewrites RocksDB's files)
    listing = _listing(tmp_path)
    onts = []
    for name in BAD_ONTOLOGIES:
        dst = tmp_path / name
        dst.write_bytes((FIXTURES / name).read_bytes())
        onts.append((dst, _digest(dst)))
    jobs = [(ont, cmd) for ont, _ in onts for cmd in _commands(kb_path, "--ontology", str(ont))]
    with ThreadPoolExecutor(max_workers=3) as pool:
        results = list(pool.map(lambda job: _run(job[1]), jobs))
    for (ont, cmd), r in zip(jobs, results):
        _assert_refused(r, ont.name)
    for ont, digest in onts:
        assert _digest(ont) == digest
    assert file_digest(kb_path) == kb_digest
    assert _listing(tmp_path) == sorted(listing + BAD_ONTOLOGIES)
    with KnowledgeBase.open(kb_path) as kb:
        assert kb.load("sound the alert") == examples.sound_the_alert()
    print(f"\nreliability/files: {len(onts)} broken ontology files x 2 commands refused "
          "naming the file; the KB and the files left untouched")
