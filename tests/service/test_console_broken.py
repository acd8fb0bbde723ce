"""The console's Browse tab shows a structure a raw SPARQL update tore as broken, naming the
shape, in a real headless Chromium against a real ``taskkb serve`` (skipped without Chromium)."""

from __future__ import annotations

from kb import KnowledgeBase, codec, examples
from tests.conftest import TOKEN
from tests.service.test_console import _screenshot, browser  # noqa: F401 - the fixture

SOUND = codec.root_iri("task", "sound the alert")


def test_browse_shows_a_broken_structure(browser, tmp_path):  # noqa: F811
    from tests.service.test_serve import serving
    kb_path = tmp_path / "kb"
    with KnowledgeBase.open(kb_path) as kb:
        kb.save(examples.sound_the_alert())
        kb.save(examples.talk_about_the_robots())
        kb.sparql(f"DELETE WHERE {{ GRAPH <{SOUND}> {{ <{SOUND}/item/2> tk:activityLabel ?a }} }}")
    with serving(kb_path, "--token", TOKEN) as served:
        page = browser(served.url + "/")
        page.click("#tabs button[data-tab=browse]")
        page.wait("document.querySelectorAll('#activity-list li').length >= 2")
        page.click("#activity-list li[data-label='sound the alert']")
        badge = page.wait("document.querySelector('#browse-title .broken')?.textContent")
        assert badge == "broken: tks:ActivityItemShape"
        assert page.js("document.getElementById('browse-error').hidden")  # shown, not an error box
        desc = page.js("document.getElementById('browse-desc').textContent")
        assert "sound the alert" in desc and "tk:activityLabel" in desc
        assert page.js("document.querySelector(\"#activity-list li[data-label='sound the "
                       "alert'] .broken\").textContent") == badge
        assert page.js("document.querySelectorAll('#graph *').length") == 0
        _screenshot(page, tmp_path / "console-broken.png")
        # a sound one next to it still draws
        page.click("#activity-list li[data-label='talk about the robots']")
        page.wait("document.getElementById('browse-title').textContent.startsWith('talk about')"
                  " && document.querySelectorAll('#graph *').length > 0")
        assert page.js("document.querySelector('#browse-title .broken')") is None
