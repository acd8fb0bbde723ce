"""The taskkb console script, run as a user runs it: exit codes and one-line errors."""

import os
import subprocess
import sys

from tests.conftest import FIXTURES


def taskkb(*args, env_kb=None, cwd=None):
    env = dict(os.environ)
    if env_kb:
        env["TASKKB_KB"] = str(env_kb)
    return subprocess.run([sys.executable, "-m", "service.cli", *args], capture_output=True,
                          text=True, env=env, cwd=cwd, timeout=300)


def assert_one_line_failure(r):
    assert r.returncode != 0
    assert "Traceback" not in r.stderr and "Traceback" not in r.stdout
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_sparql_select_on_a_fresh_kb(kb_path):
    r = taskkb("sparql", "SELECT ?c WHERE { ?c rdfs:subClassOf tk:Clean }", "--kb", str(kb_path),
               "--format", "tsv")
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines()[0] == "c"
    assert sorted(r.stdout.splitlines()[1:]) == ["http://taskkb.org/ontology#Sweep",
                                                  "http://taskkb.org/ontology#Wipe"]


def test_sparql_ask_update_and_default_kb_from_env(kb_path):
    assert taskkb("sparql", 'INSERT DATA { kb:paul a tk:Person }', env_kb=kb_path).returncode == 0
    r = taskkb("sparql", "ASK { kb:paul a tk:Person }", env_kb=kb_path)
    assert r.returncode == 0 and r.stdout.strip() == "true"


def test_malformed_query_is_one_line(kb_path):
    r = taskkb("sparql", "SELECT ?x WHERE { ?x ?y }", "--kb", str(kb_path))
    assert_one_line_failure(r)
    assert "line 1, column" in r.stderr


def test_corrupt_kb_is_one_line(tmp_path):
    bad = tmp_path / "kb.sqlite3"
    bad.write_bytes(b"\x00garbage" * 50)
    r = taskkb("sparql", "ASK { ?s ?p ?o }", "--kb", str(bad))
    assert_one_line_failure(r)
    assert "kb.sqlite3" in r.stderr


def test_export_then_import(tmp_path):
    a, b, out = tmp_path / "a.sqlite3", tmp_path / "b.sqlite3", tmp_path / "kb.ttl"
    assert taskkb("sparql", 'INSERT DATA { kb:kevin a tk:Person ; rdfs:label "Kevin" }',
                  "--kb", str(a)).returncode == 0
    r = taskkb("export", "--kb", str(a), "--format", "turtle", "--output", str(out))
    assert r.returncode == 0, r.stderr and out.stat().st_size > 1000
    r = taskkb("import", str(out), "--kb", str(b))
    assert r.returncode == 0, r.stderr
    assert "imported" in r.stdout
    # off a terminal the progress is plain lines on stderr (service/progress.py)
    assert "importing kb.ttl: done, " in r.stderr and "\x1b[" not in r.stderr
    r = taskkb("sparql", 'SELECT ?l WHERE { kb:kevin rdfs:label ?l }', "--kb", str(b),
               "--format", "tsv")
    assert r.stdout.splitlines() == ["l", "Kevin"]


def test_import_of_malformed_file_is_one_line(kb_path):
    r = taskkb("import", str(FIXTURES / "malformed.owl"), "--kb", str(kb_path))
    assert_one_line_failure(r)
    assert "malformed.owl:7" in r.stderr


def test_export_to_xml_stdout(kb_path):
    r = taskkb("export", "--kb", str(kb_path), "--format", "xml")
    assert r.returncode == 0 and r.stdout.lstrip().startswith("<?xml")


def test_bad_option_values(kb_path):
    assert_one_line_failure(taskkb("export", "--kb", str(kb_path), "--format", "json"))
    assert_one_line_failure(taskkb("sparql", "ASK {}", "--kb", str(kb_path), "--format", "yaml"))


def test_help_lists_every_subcommand():
    r = taskkb("--help")
    for name in ("demo", "serve", "sparql", "teach", "export", "import"):
        assert name in r.stdout


def test_demo_writes_a_report(tmp_path):
    """The demo's knowledge-base part alone (``--only none``): the whole demo, scenarios and
    all, runs once in tests/sim/test_demo_lab.py."""
    from kb import examples
    from service.demo import QUERIES
    out = tmp_path / "out"
    r = taskkb("demo", "--output", str(out), "--only", "none")
    assert r.returncode == 0, r.stderr
    report = (out / "report.md").read_text()
    assert r.stdout.splitlines()[-1] == f"report written to {out / 'report.html'}"
    assert "Sim(Sweep, Wipe) = 0.67" in report and "Sim(Unwrap, Wipe) = 0.40" in report
    assert "ROUND TRIP DIFFERS" not in report
    assert report.count("round trip identical") == len(examples.ALL)
    for title, _query in QUERIES:
        assert f"### {title}" in report
    assert "ASK: is there a todolist with two tries per item? true" in report
    assert "tk:Wipe" in report.split("### Every kind of cleaning")[1]
    assert (out / "kb.ttl").read_bytes().lstrip().startswith(b"@prefix")
    assert report.rstrip().splitlines()[-1].startswith("Finished in ")


def test_demo_names_its_scenarios_when_one_is_unknown(tmp_path):
    r = taskkb("demo", "--output", str(tmp_path / "out"), "--only", "lab,moon")
    assert_one_line_failure(r)
    assert "'moon' is not a scenario" in r.stderr and "set_the_table" in r.stderr


def test_every_kb_command_takes_a_sparql_server_url(remote_url, tmp_path):
    """``--kb URL`` (and ``$TASKKB_KB``) reach the remote backend: import, query, export."""
    from kb import KnowledgeBase, examples
    dump = tmp_path / "in.ttl"
    with KnowledgeBase.open(tmp_path / "file.sqlite3") as kb:
        kb.save(examples.patrol_the_lab())
        dump.write_bytes(kb.export("turtle"))
    r = taskkb("import", str(dump), "--kb", remote_url)
    assert r.returncode == 0, r.stderr
    r = taskkb("sparql", 'SELECT ?t WHERE { ?t rdfs:label "patrol the lab" }', "--format", "tsv",
               env_kb=remote_url)
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines()[1:] == ["http://taskkb.org/kb/activity/patrol-the-lab"]
    out = tmp_path / "out.ttl"
    r = taskkb("export", "--kb", remote_url, "--output", str(out))
    assert r.returncode == 0, r.stderr
    with KnowledgeBase.open(tmp_path / "back.sqlite3") as kb:
        kb.import_file(out)
        assert kb.load("patrol the lab") == examples.patrol_the_lab()


def test_an_unreachable_server_is_one_line():
    from tests.oxigraph import free_port
    r = taskkb("sparql", "ASK {}", "--kb", f"http://127.0.0.1:{free_port()}")
    assert_one_line_failure(r)
    assert "is not answering" in r.stderr


def _read_until(fd: int, needle: bytes, seen: bytearray, start: int = 0,
                limit: float = 240) -> int:
    """Read the terminal into ``seen`` until ``needle`` is there at or after ``start``; the
    index just past it (so the next prompt waited for is a new one, not one seen before)."""
    import select
    import time
    deadline = time.monotonic() + limit
    while seen.find(needle, start) < 0:
        left = deadline - time.monotonic()
        assert left > 0, f"{needle!r} not seen in {bytes(seen)[-400:]!r}"
        ready, _, _ = select.select([fd], [], [], min(left, 1.0))
        if ready:
            try:
                seen += os.read(fd, 4096)
            except OSError:  # the child closed the terminal
                assert seen.find(needle, start) >= 0, bytes(seen)[-400:]
                break
    return seen.find(needle, start) + len(needle)


def test_teach_on_a_terminal_edits_lines_keeps_history_and_no_banner(kb_path, tmp_path):
    """``taskkb teach`` on a real pseudo-terminal: Up recalls the last line (GNU readline), the
    line can be edited before Enter, pybullet's banner stays out of the dialog, and the
    history is kept for the next session."""
    import pty
    master, slave = pty.openpty()
    env = {**os.environ, "XDG_STATE_HOME": str(tmp_path / "state"), "TERM": "xterm"}
    proc = subprocess.Popen([sys.executable, "-m", "service.cli", "teach", "--kb", str(kb_path),
                             "--max-time", "20"], stdin=slave, stdout=slave, stderr=slave,
                            env=env, close_fds=True)
    os.close(slave)
    seen = bytearray()
    try:
        # each prompt waited for is the next one: keys sent before readline has the terminal
        # again would be echoed by the terminal itself (a race the machine's load decides)
        at = _read_until(master, b"you: ", seen)
        os.write(master, b"say hi\r")
        at = _read_until(master, b"success after", seen, at)
        at = _read_until(master, b"you: ", seen, at)
        # Up: the last line again; Ctrl-E, then "there" appended: "say hi there"
        os.write(master, b"\x1b[A\x05 there\r")
        at = _read_until(master, b"<hi there>", seen, at)
        at = _read_until(master, b"you: ", seen, at)
        os.write(master, b"bye\r")
        _read_until(master, b"Goodbye", seen, at)
        assert proc.wait(timeout=60) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(master)
    text = bytes(seen).decode(errors="replace")
    assert "pybullet build time" not in text and "^[[A" not in text
    assert text.count("success after") == 2
    history = (tmp_path / "state" / "taskkb" / "teach_history").read_text().splitlines()
    assert history[-3:] == ["say hi", "say hi there", "bye"]


def test_teach_from_a_pipe_prints_the_dialog_only(kb_path):
    r = subprocess.run([sys.executable, "-m", "service.cli", "teach", "--kb", str(kb_path),
                        "--max-time", "20"], input="say hello\nbye\n", capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "pybullet" not in r.stdout + r.stderr
    assert r.stdout.splitlines()[-4:] == ["robot: Ok, I will say hello.", "     0.0 s  <hello>",
                                          "robot: say: success after 0.9 sim seconds.",
                                          "robot: Goodbye."]
