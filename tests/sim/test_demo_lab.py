"""The lab demo scenario end to end: tasks taught by dialog (figs. 6, 7, 11-13) run on the
robot like the hand-written ones, and the pictures are written."""

from __future__ import annotations

import importlib
import struct

from kb import KnowledgeBase, examples

demo = importlib.import_module("service.scenarios.10_lab")


def test_lab_demo_teaches_by_dialog_and_runs_both_experiments(tmp_path):
    lines: list[str] = []
    with KnowledgeBase.open(tmp_path / "kb.sqlite3") as kb:
        # as in `taskkb demo`, the KB already holds the hand-written seed copies
        for make in (examples.drive_around_the_lab, examples.patrol_the_lab,
                     examples.talk_about_the_robots):
            kb.save(make())
        demo.run(kb, lines.append, tmp_path)
        assert kb.load("patrol the lab").contingencies[0].activity == "sound the alert"
    text = "\n".join(lines)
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
