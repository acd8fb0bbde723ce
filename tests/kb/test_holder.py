"""One process at a time holds a KB directory; a second one goes through its store server or
is told in one line who holds it (issue 12, part 1) -- never RocksDB's raw lock error."""

import subprocess
import sys
import textwrap

import pytest

from kb import KnowledgeBase, examples
from ontology.errors import KBFileError

HOLD = textwrap.dedent("""
    import sys
    from kb import KnowledgeBase, examples
    kb = KnowledgeBase.{how}(sys.argv[1])
    kb.save(examples.sound_the_alert())
    print("ready", flush=True)
    sys.stdin.readline()
    kb.close()
""")


def _holder(path, how):
    proc = subprocess.Popen([sys.executable, "-c", HOLD.format(how=how), str(path)],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready"
    return proc


def _release(proc):
    proc.stdin.write("\n")
    proc.stdin.flush()
    proc.wait(30)


def test_a_directory_held_in_another_process_names_it(kb_path):
    proc = _holder(kb_path, "open")
    try:
        with pytest.raises(KBFileError) as err:
            KnowledgeBase.open(kb_path)
        message = str(err.value)
        assert f"in use by process {proc.pid}" in message and "\n" not in message
        assert "LOCK" not in message and "Resource temporarily" not in message
    finally:
        _release(proc)
    with KnowledgeBase.open(kb_path) as kb:  # free again once the holder closed it
        assert kb.exists("sound the alert")


def test_a_directory_held_by_a_store_process_is_reached_through_it(kb_path):
    proc = _holder(kb_path, "serve")
    try:
        with KnowledgeBase.open(kb_path) as kb:
            assert kb.backend.shared and kb.exists("sound the alert")
            kb.save(examples.patrol_the_lab())  # written through the holder's server
    finally:
        _release(proc)
    with KnowledgeBase.open(kb_path) as kb:
        assert {s.label for s in kb.structures()} == {"sound the alert", "patrol the lab"}


def test_the_cli_on_a_directory_that_taskkb_serve_holds(kb_path):
    proc = _holder(kb_path, "serve")
    try:
        r = subprocess.run([sys.executable, "-m", "service.cli", "sparql",
                            "SELECT ?l WHERE { ?t a tk:Task ; rdfs:label ?l }", "--kb",
                            str(kb_path), "--format", "tsv"],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        assert "sound the alert" in r.stdout
    finally:
        _release(proc)


def test_two_opens_in_one_process_share_the_store(kb_path):
    with KnowledgeBase.open(kb_path) as a, KnowledgeBase.open(kb_path) as b:
        a.save(examples.sound_the_alert())
        assert b.exists("sound the alert")
    with KnowledgeBase.open(kb_path) as c:
        assert c.exists("sound the alert")
