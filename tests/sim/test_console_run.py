"""The console's Run tab asks for faults and a seed (issue #14 item 1): driven in a real
headless Chromium against a real ``taskkb serve`` (skipped without /usr/bin/chromium)."""

from __future__ import annotations

import pytest

from kb import KnowledgeBase, examples
from tests.conftest import TOKEN
from tests.service.test_console import browser  # noqa: F401  (the fixture)


@pytest.fixture
def served(tmp_path):
    from tests.service.test_serve import serving
    kb_path = tmp_path / "console.sqlite3"
    with KnowledgeBase.open(kb_path) as kb:
        kb.save(examples.set_the_table())
    with serving(kb_path, "--token", TOKEN) as server:
        yield server


def test_run_tab_sends_faults_and_seed(browser, served):  # noqa: F811
    page = browser(served.url + "/")
    page.click("#tabs button[data-tab=run]")
    page.wait("document.getElementById('run-world').options.length > 0")
    page.js("document.getElementById('run-activity').value = 'set the table'")
    page.js("document.getElementById('run-world').value = 'kitchen'")
    page.js("document.getElementById('run-max').value = '20'")
    page.type("run-seed", "3")
    page.type("run-drop", "1")
    page.click("#run-go")
    page.wait("document.getElementById('run-status').textContent.startsWith('status')", 180)
    status = page.js("document.getElementById('run-status').textContent")
    assert status.startswith("status: timeout") and "max_time 20" in status
    rows = page.js("[...document.querySelectorAll('#transcript tr')].slice(1)"
                   ".map(tr => tr.children[1].textContent + ' ' + tr.children[2].textContent)")
    assert any(r.startswith("fault ") and "fault=drop" in r for r in rows), rows
    assert any(r.startswith("retry ") for r in rows), rows
