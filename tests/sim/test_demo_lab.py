"""``taskkb demo`` end to end, run once (it is the slowest thing the suite does) and checked
through what it leaves: the report, the pictures, the KB and its export.

The lab scenario is checked in detail here (tasks taught by dialog, figs. 6, 7, 11-13, run on
the robot like the hand-written ones); the other scenarios' algorithms have their own tests,
so here each must only have run, in order, and left its section and timing in the report.
``tests/service/test_cli.py`` checks the demo's knowledge-base part alone (``--only none``)."""

from __future__ import annotations

import struct
import subprocess
import sys

import pytest

from kb import KnowledgeBase
from service.demo import scenario_modules, scenario_name


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    """The folder ``taskkb demo`` wrote, and its report's text."""
    out = tmp_path_factory.mktemp("demo")
    r = subprocess.run([sys.executable, "-m", "service.cli", "demo", "--output", str(out),
                        "--quiet"], capture_output=True, text=True, timeout=1800)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == f"report written to {out / 'report.html'}"
    return out, (out / "report.md").read_text()


def test_the_report_has_every_scenario_in_order_with_its_time(demo):
    _, report = demo
    positions = []
    for module in scenario_modules():
        assert f"## {module.TITLE}" in report, module.__name__
        positions.append(report.index(f"## {module.TITLE}"))
        assert f"({scenario_name(module)}: " in report
    assert positions == sorted(positions)
    assert "Sim(Sweep, Wipe) = 0.67" in report and "ROUND TRIP DIFFERS" not in report
    assert report.rstrip().splitlines()[-1].startswith("Finished in ")


def test_the_kb_it_leaves_holds_what_the_scenarios_taught(demo):
    out, report = demo
    with KnowledgeBase.open(out / "kb") as kb:
        assert kb.load("patrol the lab").contingencies[0].activity == "sound the alert"
        labels = {a.label for a in kb.structures()}
    listed = report.split("## Everything the robot learned, in one knowledge base")[1]
    for label in labels:
        assert f"'{label}'" in listed
    assert (out / "kb.ttl").stat().st_size > 10_000


def test_lab_demo_teaches_by_dialog_and_runs_both_experiments(demo):
    tmp_path, report = demo
    lab_title = next(m.TITLE for m in scenario_modules() if scenario_name(m) == "lab")
    text = report.split(f"## {lab_title}")[1].split("\n## ")[0]
    lines = text.splitlines()
    # fig. 7 trained while the robot followed Kevin: the on-the-fly offer, the readback of
    # the three "come here"s grounded where Kevin stood, and the resume question
    assert "<I don't understand. Did you want to teach me Drive around the lab?>" in text
    assert ("<Yes. You said go to the door. Go to the QRIOs. Go to the AIBOs. Is this "
            "correct?>") in text
    assert "<Ok. When I'm finished with that shall I resume patrol the lab?>" in text
    # every taught structure was checked against the paper before the runs
    assert any(line.startswith("Taught by dialog") for line in lines), lines[:3]
    assert "### patrol the lab: success" in text and "### give the lab tour: success" in text
    patrol = text.split("### give the lab tour")[0]
    order = [w for w in ("<hi Kevin>", "<intruder alert>", "<hi Kevin>")]
    pos = [patrol.index(order[0]), patrol.index(order[1], patrol.index(order[0]))]
    assert pos == sorted(pos) and patrol.count("interrupt: you see someone") == 3
    tour = text.split("### give the lab tour")[1]
    for a, b in (("<unfortunately Kevin is not around", "<Paul, could you please"),
                 ("<Paul, could you please", "retry talk about the robots"),
                 ("retry talk about the robots", "<Kevin, could you please"),
                 ("<Kevin, could you please", "<thank you for visiting>")):
        assert tour.index(a) < tour.index(b)
    for name in ("lab-patrol-training.png", "lab-patrol-path.png", "lab-patrol-scene.png",
                 "lab-tour-path.png", "lab-tour-scene.png"):
        data = (tmp_path / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n"
        w, h = struct.unpack(">II", data[16:24])
        assert w >= 300 and h >= 300 and len(data) > 2000
