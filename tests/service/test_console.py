"""The web console (issue 6 part 3): the page and its static files through the real app, and
the page driven in a real headless Chromium against a real ``taskkb serve``.

The browser test talks to Chromium over its DevTools protocol (a websocket, ``websocket-client``)
and works the page as a user would: types the token and a query, presses buttons, clicks the
lab map; then checks what the page shows and what the service stored. It is skipped when
``/usr/bin/chromium`` is absent (Debian's ``chromium`` package).
"""

from __future__ import annotations

import base64
import json
import shutil
import subprocess
import time
from pathlib import Path

import httpx
import pytest

from kb import KnowledgeBase, examples
from kb.provenance import acting_as
from kb.structures import Task
from reasoning.task_graph import learn_demonstrations
from tests.conftest import TOKEN
from tests.reasoning.test_task_inference import PICK_AND_PLACE, UNWRAP

CHROMIUM = Path("/usr/bin/chromium")
CONSOLE = Path(__file__).resolve().parents[2] / "service" / "console"


# ------------------------------------------------------------------ served files

@pytest.mark.parametrize("path, ctype, marker", [
    ("/", "text/html", '<script src="/console/app.js">'),
    ("/console/index.html", "text/html", "<nav id=\"tabs\">"),
    ("/console/app.js", "text/javascript", "async function api("),
    ("/console/style.css", "text/css", "section.tab"),
])
def test_page_and_static_files_are_served(reader, path, ctype, marker):
    r = reader.get(path)
    assert r.status_code == 200
    assert r.headers["content-type"].startswith(ctype)
    assert marker in r.text


def test_page_fetches_nothing_from_elsewhere(reader):
    for name in ("index.html", "app.js", "style.css"):
        text = reader.get(f"/console/{name}").text
        # namespace IRIs are names, not fetched
        for name_only in ("http://www.w3.org/2000/svg", "http://taskkb.org/ontology#",
                          "http://taskkb.org/kb/"):
            text = text.replace(name_only, "")
        assert "http://" not in text
        assert "https://" not in text and "//cdn" not in text


@pytest.mark.parametrize("path", [
    "/console/../service/app.py", "/console/..%2Fapp.py", "/console/%2e%2e%2fapp.py",
    "/console/..%2F..%2Fpyproject.toml", "/console/routes/console.py", "/console/nope.js",
    "/console/%2Fetc%2Fpasswd", "/console/__init__.py", "/console/.", "/console/%2e%2e",
])
def test_path_traversal_is_refused(reader, path):
    r = reader.get(path)
    assert r.status_code == 404, (path, r.status_code)
    assert "root:" not in r.text and "import" not in r.text
    assert r.json()["detail"]


def test_world_endpoint(reader):
    assert set(reader.get("/console/api/worlds").json()) >= {"lab", "kitchen", "arena",
                                                              "sorting"}
    lab = reader.get("/console/api/worlds/lab").json()
    assert lab["world"] == "lab"
    assert {"door", "QRIOs", "AIBOs", "lab center"} <= set(lab["locations"])
    assert all(len(xy) == 2 for xy in lab["locations"].values())
    assert lab["obstacles"] and {"from", "to"} == set(lab["obstacles"][0])
    arena = reader.get("/console/api/worlds/arena").json()
    assert arena["targets"] and {"name", "color", "at"} <= set(arena["targets"][0])
    r = reader.get("/console/api/worlds/atlantis")
    assert r.status_code == 404 and "atlantis" in r.json()["detail"]


def test_world_endpoint_needs_no_token_and_changes_nothing(reader):
    before = reader.get("/activities").json()
    assert reader.get("/console/api/worlds/kitchen").status_code == 200
    assert reader.get("/activities").json() == before


# ------------------------------------------------------------------ the browser

class DevTools:
    """A minimal Chrome DevTools Protocol client over one page's websocket."""

    def __init__(self, ws_url: str):
        import websocket
        self.ws = websocket.create_connection(ws_url, timeout=30, suppress_origin=True)
        self.next_id = 0

    def call(self, method: str, **params):
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == self.next_id:
                if "error" in msg:
                    raise AssertionError(f"{method}: {msg['error']}")
                return msg.get("result", {})

    def js(self, expression: str):
        r = self.call("Runtime.evaluate", expression=expression, awaitPromise=True,
                      returnByValue=True)
        if "exceptionDetails" in r:
            raise AssertionError(f"JS failed: {expression}: {r['exceptionDetails']}")
        return r["result"].get("value")

    def wait(self, expression: str, limit: float = 60.0):
        """Poll ``expression`` until it is truthy (the page answers asynchronously)."""
        deadline = time.monotonic() + limit
        while True:
            value = self.js(expression)
            if value:
                return value
            if time.monotonic() > deadline:
                shown = self.js("[...document.querySelectorAll('.error')]"
                                ".map(e => e.textContent).join(' | ')")
                raise AssertionError(f"timed out waiting for {expression!r}; error box: "
                                     f"{shown!r}")
            time.sleep(0.05)

    def type(self, element_id: str, text: str):
        """Focus a field, select what it holds and type ``text`` over it as keyboard input
        (an empty ``text`` presses Backspace)."""
        self.js(f"(() => {{ const e = document.getElementById({element_id!r}); e.focus(); "
                f"e.select(); }})()")
        if text:
            self.call("Input.insertText", text=text)
        else:
            for kind in ("keyDown", "keyUp"):
                self.call("Input.dispatchKeyEvent", type=kind, key="Backspace",
                          code="Backspace", windowsVirtualKeyCode=8)

    def type_into(self, selector: str, text: str):
        """Like :meth:`type`, for an element found by a CSS selector."""
        self.js(f"(() => {{ const e = document.querySelector({selector!r}); e.focus(); "
                f"e.select(); }})()")
        self.call("Input.insertText", text=text)

    def click(self, selector: str):
        """A real mouse click at the centre of the element."""
        x, y = self.js(f"(() => {{ const r = document.querySelector({selector!r})"
                       f".getBoundingClientRect(); return [r.x + r.width / 2, "
                       f"r.y + r.height / 2]; }})()")
        self.click_at(x, y)

    def click_at(self, x: float, y: float):
        for kind in ("mousePressed", "mouseReleased"):
            self.call("Input.dispatchMouseEvent", type=kind, x=x, y=y, button="left",
                      clickCount=1)

    def close(self):
        self.ws.close()


@pytest.fixture
def browser(tmp_path):
    """A headless Chromium started on a private profile, and a function that opens a URL."""
    if not CHROMIUM.exists():
        pytest.skip("the browser test needs Debian's chromium at /usr/bin/chromium "
                    "(apt-get install chromium)")
    pytest.importorskip("websocket", reason="the browser test needs websocket-client")
    profile = tmp_path / "chromium-profile"
    proc = subprocess.Popen([str(CHROMIUM), "--headless", "--no-sandbox", "--disable-gpu",
                             "--remote-debugging-port=0", f"--user-data-dir={profile}",
                             "--no-first-run", "--disable-background-networking",
                             "--disable-component-update", "--disable-sync",
                             "--window-size=1280,900", "about:blank"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    tools: list[DevTools] = []
    try:
        port_file = profile / "DevToolsActivePort"
        deadline = time.monotonic() + 60
        while not (port_file.exists() and port_file.read_text().strip()):
            if proc.poll() is not None or time.monotonic() > deadline:
                pytest.fail("chromium did not start its DevTools endpoint")
            time.sleep(0.05)
        port = int(port_file.read_text().split()[0])

        def open_page(url: str) -> DevTools:
            pages = [p for p in httpx.get(f"http://127.0.0.1:{port}/json/list").json()
                     if p["type"] == "page"]
            tool = DevTools(pages[0]["webSocketDebuggerUrl"])
            tools.append(tool)
            tool.call("Page.enable")
            tool.call("Runtime.enable")
            tool.call("Page.navigate", url=url)
            tool.wait("document.readyState === 'complete' && "
                      "document.getElementById('teach-world').options.length > 0")
            return tool
        yield open_page
    finally:
        for t in tools:
            t.close()
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        shutil.rmtree(profile, ignore_errors=True)


def tour(stops: list[str]) -> Task:
    """A task "tour" that goes to ``stops`` in turn."""
    n = len(stops)
    return Task.from_dict({"label": "tour", "kind": "task", "first": "1", "contingencies": [],
                           "items": [{"id": str(i + 1), "kind": "activity", "activity": "go to",
                                      "params": {"location": s}, "text": f"go to the {s}",
                                      "on_success": str(i + 2) if i + 1 < n else None}
                                     for i, s in enumerate(stops)]})


@pytest.fixture
def served(tmp_path):
    """A real ``taskkb serve`` over a KB holding the seed cases and a sandwich task graph."""
    from tests.service.test_serve import serving
    kb_path = tmp_path / "console.sqlite3"
    with KnowledgeBase.open(kb_path) as kb:
        for make in (examples.patrol_the_lab, examples.drive_around_the_lab,
                     examples.sound_the_alert, examples.deliver_the_box,
                     examples.talk_about_the_robots, examples.set_the_table):
            kb.save(make())
        learn_demonstrations(kb, "sandwich", [PICK_AND_PLACE, UNWRAP, PICK_AND_PLACE])
        # "tour", replaced once: alice taught three stops, then bob replaced them with two
        with acting_as("alice", how="dialog"):
            kb.save(tour(["door", "QRIOs", "AIBOs"]))
        with acting_as("bob", how="dialog"):
            kb.save(tour(["door", "lab center"]))
    with serving(kb_path, "--token", TOKEN) as server:
        yield server


def test_console_in_headless_chromium(browser, served, tmp_path):
    page = browser(served.url + "/")
    auth = {"Authorization": f"Bearer {TOKEN}"}

    # the token, typed once, kept in sessionStorage
    page.type("token", TOKEN)
    page.js("document.getElementById('token').blur()")
    assert page.js("sessionStorage.getItem('taskkb-token')") == TOKEN

    # SPARQL: type a query, press the button, read the table
    page.click("#tabs button[data-tab=sparql]")
    page.type("sparql-query", 'SELECT ?label WHERE { ?t a tk:Task ; rdfs:label ?label } '
                              'ORDER BY ?label')
    page.click("#sparql-run")
    page.wait("document.querySelectorAll('#sparql-results tr').length > 1")
    cells = page.js("[...document.querySelectorAll('#sparql-results td')]"
                    ".map(td => td.textContent)")
    assert "patrol the lab" in cells and "drive around the lab" in cells
    assert page.js("document.querySelector('#sparql-results th').textContent") == "label"

    # a malformed query: the service's detail text shows, and only it: the last good table goes
    page.type("sparql-query", "SELECT ?x WHERE {")
    page.click("#sparql-run")
    error = page.wait(shown_error("sparql"))
    assert error.startswith("400")
    detail = httpx.get(served.url + "/sparql", params={"query": "SELECT ?x WHERE {"}).json()
    assert detail["detail"] in error
    assert page.js("document.querySelectorAll('#sparql-results tr').length") == 0
    assert page.js("document.getElementById('sparql-status').textContent") == ""
    _screenshot(page, tmp_path / "console-sparql-error.png")
    # the error is the SPARQL tab's: it does not follow to another tab, and stays on its own
    page.click("#tabs button[data-tab=teach]")
    assert page.js("[...document.querySelectorAll('.error')].filter(e => e.offsetParent)"
                   ".length") == 0
    page.click("#tabs button[data-tab=sparql]")
    assert page.js("!document.getElementById('sparql-error').hidden")
    page.type("sparql-query", "ASK { ?s ?p ?o }")
    page.click("#sparql-run")
    page.wait("document.getElementById('sparql-status').textContent === 'ASK: true'")
    assert page.js("document.getElementById('sparql-error').hidden")  # cleared by the next

    # Teach: chat, then click on the map near the QRIOs and say "come here"
    page.click("#tabs button[data-tab=teach]")
    page.type("chat-text", "Let me show you what to do when I say errand")
    page.click("#chat-send")
    page.wait("document.querySelectorAll('#chat .robot').length >= 1")
    assert page.js("document.querySelector('#chat .robot').textContent") == "Ok, let's begin."
    assert page.js("document.getElementById('chat-training').textContent") == "errand"
    x, y = page.js("(() => { const c = document.getElementById('map'); "
                   "const r = c.getBoundingClientRect(); "
                   "const [px, py] = teach.view.toPx([9.2, 3.4]); "
                   "return [r.left + px * r.width / c.width, r.top + py * r.height / c.height]; })()")
    page.click_at(x, y)
    at = page.js("teach.at")
    assert abs(at[0] - 9.2) < 0.1 and abs(at[1] - 3.4) < 0.1
    page.type("chat-text", "Come here")
    page.click("#chat-send")
    page.wait("document.querySelectorAll('#chat .robot').length >= 2")
    replies = page.js("[...document.querySelectorAll('#chat .robot')].map(d => d.textContent)")
    assert replies == ["Ok, let's begin.", "Ok, the QRIOs."]
    stored = httpx.get(served.url + "/activities/errand").json()
    assert [i["params"] for i in stored["items"]] == [{"location": "QRIOs"}]
    _screenshot(page, tmp_path / "console-teach.png")
    # a reload keeps the chat: the lines, the dialog (its session goes on), where you stand
    lines = page.js("[...document.querySelectorAll('#chat div')].map(d => d.textContent)")
    session = page.js("teach.session")
    page.call("Page.reload")
    page.wait("document.readyState === 'complete' && teach.world && "
              "document.querySelectorAll('#chat div').length > 0")
    assert page.js("[...document.querySelectorAll('#chat div')].map(d => d.textContent)") == lines
    assert page.js("teach.session") == session
    assert page.js("document.getElementById('chat-training').textContent") == "errand"
    assert page.js("teach.at") == at
    page.type("chat-text", "Say errand done")
    page.click("#chat-send")
    page.wait("document.querySelectorAll('#chat .robot').length >= 3")
    assert page.js("document.getElementById('teach-error').hidden")
    stored = httpx.get(served.url + "/activities/errand").json()
    assert stored["items"][0]["params"] == {"location": "QRIOs"}
    assert len(stored["items"]) == 2

    # Browse: every stored activity listed; patrol the lab drawn with its loop and contingency
    page.click("#tabs button[data-tab=browse]")
    page.wait("document.querySelectorAll('#activity-list li').length >= 7")
    listed = page.js("[...document.querySelectorAll('#activity-list li')].map(li => li.dataset.label)")
    assert {"patrol the lab", "deliver the box", "errand", "sandwich",
            "talk about the robots", "set the table"} <= set(listed)
    page.click("#activity-list li[data-label='patrol the lab']")
    page.wait("document.querySelectorAll('#graph svg g.node').length > 0")
    nodes = page.js(NODE_TEXTS)
    texts = page.js("[...document.querySelectorAll('#graph svg text')].map(t => t.textContent)")
    assert "drive around the lab [while Kevin is not here]" in nodes
    assert "while Kevin is not here" in nodes
    assert "meanwhile if you see someone: sound the alert (then resume)" in nodes
    assert {"yes", "no", "meanwhile"} <= set(texts)
    # the service drew it (Graphviz): the page shows that SVG, in the font it names
    assert page.js("document.querySelector('#graph svg text').getAttribute('font-family')"
                   ) == "DejaVu Sans"
    page.wait("document.getElementById('browse-desc').textContent.length > 0")
    _screenshot(page, tmp_path / "console-browse.png")
    # a behavior network: link types by colour
    page.click("#activity-list li[data-label='deliver the box']")
    page.wait("document.getElementById('browse-title').textContent.startsWith('deliver the box')")
    page.wait("document.querySelectorAll('#graph svg g.edge.link').length > 0")
    strokes = set(page.js("[...document.querySelectorAll('#graph svg g.edge.link:not(.init) "
                          "path')].map(p => p.getAttribute('stroke'))"))
    legend = page.js("[...document.querySelectorAll('#graph svg g.edge.legend text')]"
                     ".map(t => t.textContent)")
    assert legend == ["permanent", "enabling", "ordering"]
    links = {lk["type"] for lk in httpx.get(served.url + "/activities/deliver the box")
             .json()["links"]}
    assert len(strokes) == len(links)
    _screenshot(page, tmp_path / "console-network.png")
    # a task graph: weights on the edges
    page.click("#activity-list li[data-label='sandwich']")
    page.wait("document.getElementById('browse-title').textContent.startsWith('sandwich') && "
              "!!document.querySelector('#graph svg g.node.vertex')")
    texts = page.js("[...document.querySelectorAll('#graph svg text')].map(t => t.textContent)")
    assert any(t.startswith("3") for t in texts)  # Reach -> Take seen in all 3 demonstrations
    _screenshot(page, tmp_path / "console-task-graph.png")
    # its provenance comes by SPARQL: the three demonstrations it was learned from
    page.wait("document.getElementById('prov-from') && "
              "document.getElementById('prov-from').textContent.includes('demonstration 2')")
    assert page.js("document.querySelector('#prov-who .how').textContent") == "demonstration"

    # provenance and history: "tour" was taught by alice, then replaced by bob
    page.click("#activity-list li[data-label='tour']")
    page.wait("document.querySelectorAll('#versions tr[data-number]').length === 2")
    who = page.js("document.getElementById('prov-who').textContent")
    assert who.startswith("taught by bob on 20") and who.endswith(", by dialog")
    assert page.js("document.querySelector('#prov-who .agent').textContent") == "bob"
    assert page.js("document.getElementById('prov-from')") is None  # a dialog: no sources
    rows = page.js("[...document.querySelectorAll('#versions tr[data-number]')]"
                   ".map(tr => [...tr.children].map(td => td.textContent))")
    assert [r[:3] for r in rows] == [["version 1", "alice", "dialog"],
                                     ["version 2", "bob", "dialog"]]
    assert rows[0][4].startswith("replaced at 20") and rows[1][4] == "current"
    drawn = ITEM_TEXTS
    page.wait(f"JSON.stringify({drawn}) === "
              "JSON.stringify(['go to the door', 'go to the lab center'])")
    assert page.js("document.getElementById('version-caption').hidden")
    page.click("#versions button.version-link[data-number='1']")
    page.wait("!document.getElementById('version-caption').hidden")
    caption = page.js("document.getElementById('version-text').textContent")
    assert caption.startswith("version 1 of 2 — replaced at 20") and "alice" in caption
    page.wait(f"{drawn}.length === 3")
    assert page.js(drawn) == ["go to the door", "go to the QRIOs", "go to the AIBOs"]
    assert page.js("document.querySelector('#versions tr.shown').dataset.number") == "1"
    assert page.js("document.getElementById('provenance').hidden")  # bob's line is not v1's
    _screenshot(page, tmp_path / "console-version.png")
    page.click("#version-back")
    page.wait("document.getElementById('version-caption').hidden")
    page.wait(f"{drawn}.length === 2")
    assert page.js(drawn) == ["go to the door", "go to the lab center"]
    assert page.js("document.querySelector('#versions tr.shown').dataset.number") == "2"
    assert not page.js("document.getElementById('provenance').hidden")
    # an activity with one version: the table says so, its sources are its demonstration
    page.click("#activity-list li[data-label='deliver the box']")
    page.wait("document.querySelectorAll('#versions tr[data-number]').length === 1")
    assert page.js("document.querySelector('#prov-who .how').textContent") == "observation"
    assert page.js("document.getElementById('prov-from').textContent").startswith(
        "derived from: demonstration 0 (by local")

    # Infer: key, stop and the scene; a select of candidates; save under a label
    page.click("#tabs button[data-tab=infer]")
    page.wait("document.getElementById('infer-graph').options.length > 0")
    # before any inference there is nothing to label, replace or save: none of it shows
    for form in ("save-form", "replace-form"):
        assert page.js(f"getComputedStyle(document.getElementById('{form}')).display") == "none"
    page.type("infer-key", "PutSomethingSomewhere")
    page.type("infer-stop", "Release")
    page.type("infer-objects", "Orange, Box, Trash, SqueezeArea, Table")
    page.click("#infer-go")
    page.wait("document.querySelector('#infer-vars select')")
    assert page.js("document.getElementById('infer-activities').textContent") == \
        "activities: Reach → Take → PutSomethingSomewhere → Release"
    options = page.js("[...document.querySelectorAll('#infer-vars select option')]"
                      ".map(o => o.value)")
    assert options == ["Box", "Trash", "SqueezeArea"]
    page.js("(() => { const s = document.querySelector('#infer-vars select'); "
            "s.value = 'Trash'; s.dispatchEvent(new Event('change')); })()")
    _screenshot(page, tmp_path / "console-infer.png")
    page.type("save-label", "put the orange into the trash")
    page.click("#save-go")
    page.wait("document.getElementById('save-status').textContent.startsWith('saved')")
    saved = httpx.get(served.url + "/activities/put the orange into the trash")
    assert saved.status_code == 200 and saved.json()["graph"] == "sandwich"
    # Browse it: taught by the token's caller, by inference, derived from the graph (a link)
    page.click("#tabs button[data-tab=browse]")
    page.wait("!!document.querySelector(\"#activity-list li[data-label='put the orange into "
              "the trash']\")")
    page.click("#activity-list li[data-label='put the orange into the trash']")
    page.wait("!!document.querySelector('#prov-from a.ref')")
    # its description and versions arrive after the provenance line and move it down: click
    # the link once the page is still (a click at the old place missed it under load in CI)
    page.wait("!document.getElementById('browse').hasAttribute('aria-busy')")
    assert page.js("document.getElementById('prov-who').textContent").startswith(
        "taught by operator on ")
    assert page.js("document.querySelector('#prov-who .how').textContent") == "inference"
    assert page.js("document.querySelector('#prov-from a.ref').textContent") == \
        "sandwich (task graph)"
    page.click("#prov-from a.ref")
    page.wait("document.getElementById('browse-title').textContent === 'sandwich (task graph)'")
    assert page.js("document.querySelector('#activity-list li.selected').dataset.label") == \
        "sandwich"
    page.click("#tabs button[data-tab=infer]")
    # the Wipe request (seed 003, fig. 5b): no Wipe in the graph; backtracking up the
    # taxonomy finds Unwrap
    page.type("infer-key", "Wipe")
    page.type("infer-start", "Take")
    page.type("infer-objects", "")
    page.click("#infer-go")
    page.wait("document.getElementById('infer-matches')?.textContent.includes('Unwrap')")
    assert page.js("document.getElementById('infer-matches').textContent").startswith(
        "key ≈ Unwrap (0.400, backtrack: Wipe → Clean → RemoveSomething)")
    # fig. 5b's "replace": Unwrap (the step found for Wipe) stands selected, Wipe in the box;
    # Replace puts Wipe in its place, Save stores the task and the graph learns the branch
    assert page.js("document.querySelector('#infer-steps button.chosen').textContent") == \
        "Unwrap"
    assert page.js("document.getElementById('replace-with').value") == "Wipe"
    page.click("#replace-go")
    page.wait("document.getElementById('infer-activities').textContent.includes('Wipe')")
    assert page.js("document.getElementById('infer-activities').textContent") == \
        "activities: Take → PutSomethingSomewhere → Wipe → PutSomethingSomewhere → Release"
    for i, value in enumerate(["Plate", "Sink"]):  # no such object seen: typed in
        page.type_into(f"#infer-vars [data-var='{i}']", value)
    page.type("save-label", "clean the plate")
    page.wait("!document.getElementById('infer-picture').hidden && "
              "document.getElementById('infer-picture').naturalWidth > 0")
    _screenshot(page, tmp_path / "console-infer-replace.png")
    page.click("#save-go")
    page.wait("document.getElementById('save-status').textContent.startsWith('saved')")
    assert "with Wipe in place of Unwrap" in page.js(
        "document.getElementById('save-status').textContent")
    plate = httpx.get(served.url + "/activities/clean the plate").json()
    assert [i["activity"].casefold() for i in plate["items"]][2] == "wipe"
    assert "Wipe" in httpx.get(served.url + "/graphs/sandwich").json()["nodes"]

    # Run: the world menu starts on the world the task was taught in (errand: the lab)
    page.click("#tabs button[data-tab=run]")
    page.wait("document.getElementById('run-world').options.length > 0")
    page.type("run-activity", "errand")
    page.js("document.getElementById('run-activity').dispatchEvent(new Event('change'))")
    assert page.js("document.getElementById('run-world').value") == "lab"
    # a run shows as it happens: the path grows on the map, the progress line counts sim time
    page.type("run-activity", "drive around the lab")
    page.type("run-max", "120")
    page.click("#run-go")
    page.wait("runView.path.length > 5 && !document.getElementById('run-progress').hidden", 120)
    assert page.js("document.getElementById('run-time').textContent").startswith("sim time ")
    page.wait("document.getElementById('run-status').textContent.startsWith('status')", 180)
    events = page.js("[...document.querySelectorAll('#transcript tr')].slice(1)"
                     ".map(tr => tr.children[1].textContent)")
    assert "goto" in events
    assert page.js("document.getElementById('run-picture').src.startsWith('data:image/png')")
    assert page.js("document.getElementById('run-picture').naturalWidth") > 0
    assert page.js("runView.path.length") > 20
    _screenshot(page, tmp_path / "console-run.png")

    # Stop: a patrol that would go on for 600 sim s ends when asked, in the service too
    page.type("run-activity", "patrol the lab")
    page.type("run-max", "600")
    page.click("#run-go")
    page.wait("runView.path.length > 0 && runView.path[runView.path.length - 1].t >= 3", 120)
    assert httpx.get(served.url + "/run").json() == [page.js("runView.id")]
    _screenshot(page, tmp_path / "console-run-live.png")
    page.click("#run-stop")
    page.wait("document.getElementById('run-status').textContent.startsWith('status')", 60)
    assert page.js("document.getElementById('run-status').textContent").startswith(
        "status: fail (stopped) after ")
    assert httpx.get(served.url + "/run").json() == []

    # an unknown activity: the detail shows, the last run's transcript and picture do not
    page.type("run-activity", "juggle")
    page.click("#run-go")
    error = page.wait(shown_error("run"))
    assert error.startswith("404") and "juggle" in error
    assert page.js("document.querySelectorAll('#transcript tr').length") == 0
    assert page.js("document.getElementById('run-picture').hidden")
    assert page.js("document.getElementById('run-status').textContent") == ""
    assert httpx.get(served.url + "/activities/juggle").status_code == 404
    _screenshot(page, tmp_path / "console-run-error.png")

    # without the token a write is refused and the page says why; nothing is stored
    page.type("token", "")
    page.js("document.getElementById('token').blur()")
    assert page.js("sessionStorage.getItem('taskkb-token')") == ""
    page.click("#tabs button[data-tab=teach]")
    assert page.js("document.getElementById('run-error').offsetParent") is None
    page.click("#chat-new")
    error = page.wait(shown_error("teach"))
    assert error.startswith("401") and "Authorization: Bearer" in error
    # a world with other places: the dialog opened there grounds the click to them
    page.type("token", TOKEN)
    page.js("document.getElementById('token').blur()")
    page.js("(() => { const s = document.getElementById('teach-world'); s.value = 'kitchen'; "
            "s.dispatchEvent(new Event('change')); })()")
    page.wait("teach.world && teach.world.world === 'kitchen'")
    kitchen = httpx.get(served.url + "/console/api/worlds/kitchen").json()["locations"]
    label, xy = min(kitchen.items())
    x, y = page.js("(() => { const c = document.getElementById('map'); "
                   "const r = c.getBoundingClientRect(); "
                   f"const [px, py] = teach.view.toPx([{xy[0]}, {xy[1]}]); "
                   "return [r.left + px * r.width / c.width, r.top + py * r.height / c.height]; })()")
    page.click_at(x, y)
    page.type("chat-text", "Let me show you what to do when I say fetch")
    page.click("#chat-send")
    page.wait("document.getElementById('chat-training').textContent === 'fetch'")
    page.type("chat-text", "Come here")
    page.click("#chat-send")
    page.wait("document.querySelectorAll('#chat .robot').length >= 2")
    items = httpx.get(served.url + "/activities/fetch").json()["items"]
    assert [i["params"] for i in items] == [{"location": label}]
    assert httpx.delete(served.url + "/activities/errand", headers=auth).status_code == 204


#: the text of each node of the structure drawn in Browse (a Graphviz node: its lines joined)
NODE_TEXTS = ("[...document.querySelectorAll('#graph svg g.node')].map(g => "
              "[...g.querySelectorAll('text')].map(t => t.textContent).join(' '))")
#: the same for a task's items only (no start and end dots)
ITEM_TEXTS = NODE_TEXTS.replace("g.node')", "g.node.item')")


def shown_error(tab: str) -> str:
    """JS: the text of ``tab``'s error box once it shows (falsy until then)."""
    return (f"!document.getElementById('{tab}-error').hidden && "
            f"document.getElementById('{tab}-error').textContent")


def _screenshot(page: DevTools, path: Path) -> None:
    shot = page.call("Page.captureScreenshot", format="png")
    path.write_bytes(base64.b64decode(shot["data"]))
    keep = Path("/tmp") / path.name  # for a person to look at after a local run
    shutil.copy(path, keep)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
