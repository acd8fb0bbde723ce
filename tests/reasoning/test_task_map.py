"""Learning a task map from one demonstration (seed 001 section III) and the vocal session."""

from __future__ import annotations

import copy

import pytest

from kb import examples
from kb.structures import ObjectState as O
from kb.structures import TaskMap, ZoneState as Z
from ontology.errors import ValidationError
from reasoning.demonstration import DemonstrationSession
from reasoning.task_map import infer_steps, learn_task_map, match_objects, parse_snapshots

BOWL_SINK, GLASS_SINK = (-0.1326, 0.0051, 0.0100), (-0.0512, 0.0123, -0.0256)
BOWL_T, GLASS_T = (-0.0432, 0.0075, -0.0212), (-0.2226, 0.0148, -0.0164)


def set_the_table_snapshots() -> list[dict]:
    """Section V-A: initial state, after the bowl moved, after the glass moved."""
    return [
        {"table": Z([]),
         "sink": Z([O("bowl", "bowl", BOWL_SINK), O("glass", "glass", GLASS_SINK)])},
        {"table": Z([O("bowl", "bowl", BOWL_T)]), "sink": Z([O("glass", "glass", GLASS_SINK)])},
        {"table": Z([O("bowl", "bowl", BOWL_T), O("glass", "glass", GLASS_T)]), "sink": Z([])},
    ]


def brief(steps):
    return [(s.primitive, s.object, s.zone) for s in steps]


def test_learning_phase_of_section_5a_gives_the_printed_map():
    tm = learn_task_map("set the table", set_the_table_snapshots())
    expected = examples.set_the_table()
    assert tm.steps == expected.steps
    assert tm.final == expected.final
    assert tm.initial == expected.initial


def test_new_object_is_a_place():
    steps, _ = infer_steps({"t": Z([])}, {"t": Z([O("a", "cup", (0.1, 0, 0))])})
    assert brief(steps) == [("place", "a", "t")]
    assert steps[0].pos == (0.1, 0, 0)


def test_vanished_object_is_a_pick():
    steps, state = infer_steps({"t": Z([O("a", "cup", (0.1, 0, 0))])}, {"t": Z([])})
    assert brief(steps) == [("pick", "a", "t")]
    assert state["t"].objects == []


def test_moved_object_is_pick_and_place_in_the_same_zone():
    steps, _ = infer_steps({"t": Z([O("a", "cup", (0.1, 0, 0))])},
                           {"t": Z([O("a", "cup", (0.2, 0, 0))])})
    assert brief(steps) == [("pick", "a", "t"), ("place", "a", "t")]
    assert steps[1].pos == (0.2, 0, 0)


def test_a_move_within_the_tolerance_is_no_step():
    steps, _ = infer_steps({"t": Z([O("a", "cup", (0.1, 0, 0))])},
                           {"t": Z([O("a", "cup", (0.12, 0.01, 0.05))])})
    assert steps == []
    steps, _ = infer_steps({"t": Z([O("a", "cup", (0.1, 0, 0))])},
                           {"t": Z([O("a", "cup", (0.12, 0.01, 0))])}, tolerance=0.01)
    assert len(steps) == 2


def test_objects_renumbered_by_perception_are_matched_by_type():
    pairs, vanished, appeared = match_objects(
        [O("0", "bowl", (0, 0, 0)), O("1", "glass", (.2, 0, 0))],
        [O("7", "glass", (.2, 0, 0)), O("8", "bowl", (0, 0, 0))])
    assert {(a.id, b.id) for a, b in pairs} == {("0", "8"), ("1", "7")}
    assert vanished == appeared == []


def test_an_object_carried_to_another_zone_under_a_new_id_keeps_its_id():
    before = {"sink": Z([O("g", "glass", (0, 0, 0))]), "table": Z([])}
    after = {"sink": Z([]), "table": Z([O("g-new", "glass", (0.1, 0, 0))])}
    steps, state = infer_steps(before, after)
    assert brief(steps) == [("pick", "g", "sink"), ("place", "g", "table")]
    assert [o.id for o in state["table"].objects] == ["g"]


def test_picks_come_before_places_in_one_interval():
    before = {"a": Z([O("x", "cup", (0, 0, 0))]), "b": Z([])}
    after = {"a": Z([O("y", "plate", (0, 0.2, 0))]), "b": Z([O("x", "cup", (0, 0, 0))])}
    steps, _ = infer_steps(before, after)
    assert brief(steps) == [("pick", "x", "a"), ("place", "y", "a"), ("place", "x", "b")]


def test_pick_without_place_leaves_the_object_out_of_the_final_state():
    tm = learn_task_map("take it away", [{"t": Z([O("c", "cup", (0, 0, 0))])}, {"t": Z([])}])
    assert brief(tm.steps) == [("pick", "c", "t")]
    assert tm.final["t"].objects == []


def test_a_snapshot_naming_one_zone_keeps_the_others():
    snaps = set_the_table_snapshots()
    partial = [snaps[0], {"sink": Z([O("glass", "glass", GLASS_SINK)])},
               {"table": Z([O("bowl", "bowl", BOWL_T)])}]
    tm = learn_task_map("x", partial)
    assert brief(tm.steps) == [("pick", "bowl", "sink"), ("place", "bowl", "table")]
    assert [o.id for o in tm.final["sink"].objects] == ["glass"]


def test_the_task_map_round_trips_through_the_kb(kb):
    tm = learn_task_map("set the table", set_the_table_snapshots())
    kb.save(tm)
    back = kb.load("set the table")
    assert isinstance(back, TaskMap) and back == tm
    rows = kb.values('SELECT ?k WHERE { ?m rdfs:label "set the table" ; a ?k }')
    assert ["http://taskkb.org/ontology#TaskMap"] in [[str(r[0])] for r in rows]


# --------------------------------------------------------------------------- bad demonstrations

@pytest.mark.parametrize("raw, needle", [
    ("nope", "expected a list"),
    ([], "at least two"),
    ([{"t": {"objects": []}}], "at least two"),
    ([{"t": {"objects": []}}, {"t": {"objects": []}}], "no change"),
    ([{"t": {"objects": []}}, {"u": {"objects": []}}], "unknown zone 'u'"),
    ([{"t": {"objects": []}}, {"t": {"objects": [{"id": "a", "type": "cup"}]}}], "pos: missing"),
    ([{"t": {"objects": []}}, {"t": {"objects": [{"type": "cup", "pos": [0, 0, 0]}]}}],
     "id: missing"),
    ([{"t": {"objects": []}}, {"t": {"objects": [{"id": "a", "pos": [0, 0, 0]}]}}],
     "type: missing"),
    ([{"t": {"objects": []}}, {"t": {"objects": [{"id": "a", "type": "c",
                                                  "pos": [0, float("nan"), 0]}]}}], "finite"),
    ([{"t": {"objects": []}, "u": {"objects": []}},
      {"t": {"objects": [{"id": "a", "type": "c", "pos": [0, 0, 0]}]},
       "u": {"objects": [{"id": "a", "type": "c", "pos": [0, 0, 0]}]}}], "also in zone"),
    ([{"t": {"objects": []}}, {"t": {"objects": [{"id": "a", "type": "c", "pos": [0, 0, 0]},
                                                 {"id": "a", "type": "c", "pos": [1, 0, 0]}]}}],
     "not unique"),
    ([{"t": []}, {"t": {"objects": []}}], "expected a JSON object"),
    ([{}, {"t": {"objects": []}}], "zones of interest"),
])
def test_bad_snapshots_are_rejected_naming_the_problem(raw, needle):
    with pytest.raises(ValidationError, match=needle):
        parse_snapshots(raw) and learn_task_map("x", parse_snapshots(raw))


# --------------------------------------------------------------------------- the vocal session

def run_session(session, snaps):
    session.command("Hello")
    session.command("Follow me")
    session.command("Stop")
    session.snapshot({"table": snaps[0]["table"]})
    session.command("Follow me")
    session.command("stop.")
    session.snapshot({"sink": snaps[0]["sink"]})
    added = []
    for snap in snaps[1:]:
        session.command("Watch")
        added.append(brief(session.snapshot(snap)))
    session.command("Completed")
    return added


def test_vocal_session_of_section_5a():
    s = DemonstrationSession("set the table")
    added = run_session(s, set_the_table_snapshots())
    assert added == [[("pick", "bowl", "sink"), ("place", "bowl", "table")],
                     [("pick", "glass", "sink"), ("place", "glass", "table")]]
    assert s.state == "completed"
    assert s.result() == examples.set_the_table()


@pytest.mark.parametrize("sequence, needle", [
    (["Watch"], "say Hello first"),
    (["Hello", "Stop"], "Follow me"),
    (["Hello", "Dance"], "not one of"),
    (["Hello", "Follow me", "Stop", "Watch"], "send the zone state"),
])
def test_session_rejects_commands_out_of_order(sequence, needle):
    s = DemonstrationSession("x")
    with pytest.raises(ValidationError, match=needle):
        for cmd in sequence:
            s.command(cmd)


def test_session_rejects_unknown_zone_and_empty_demonstration_without_changing():
    s = DemonstrationSession("x")
    for cmd in ("Hello", "Follow me", "Stop"):
        s.command(cmd)
    s.snapshot({"table": {"objects": []}})
    s.command("Watch")
    before = copy.deepcopy((s.current, s.steps, s.state))
    with pytest.raises(ValidationError, match="unknown zone 'sink'"):
        s.snapshot({"sink": {"objects": []}})
    assert (s.current, s.steps, s.state) == before
    s.snapshot({"table": {"objects": []}})
    with pytest.raises(ValidationError, match="no change"):
        s.command("Completed")
    assert s.state == "ready"
