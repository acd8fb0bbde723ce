"""A dialog task with a condition on the world, taught by POST /dialog and run by POST /run.

Seed 000's conditions are StateChecker assertions; here they look at what seed 001's robot
perceives (the zone states of the kitchen) and at the lab's door, so a dialog task calls the
"set the table" task map only when its objects are where it needs them.
"""

from __future__ import annotations

from tests.service.test_taskmaps import BOWL_T, GLASS_T, learn, obj

TIDY = "if the bowl is on the sink, set the table, otherwise say the table is set"


def teach(client, auth, world, *lines):
    sid = client.post("/dialog", json={"world": world}, headers=auth).json()["session"]
    replies = []
    for text in lines:
        r = client.post(f"/dialog/{sid}", json={"text": text}, headers=auth)
        assert r.status_code == 200, r.text
        replies.append(r.json()["replies"])
    return replies


def run(client, activity, world, max_time=240):
    r = client.post("/run", json={"activity": activity, "world": world, "max_time": max_time})
    assert r.status_code == 200, r.text
    return r.json()


def test_a_zone_condition_picks_the_branch_from_both_start_states(client, auth):
    assert learn(client, auth).status_code == 200  # the task map "set the table"
    replies = teach(client, auth, "kitchen", "When I say tidy up", TIDY, "Thank you")
    assert replies == [["Ok, let's begin."], ["Ok."], ["Task training is complete. Thank you."]]
    text = client.get("/activities/tidy up/description").json()["text"]
    assert text == ("You said if the bowl is on the sink, set the table. Otherwise, say the "
                    "table is set.")
    item = client.get("/activities/tidy up").json()["items"][0]
    assert item["condition"]["predicate"] == "in_zone" and item["condition"]["zone"] == "sink"

    # the kitchen as built: bowl and glass on the sink -> the task map runs
    done = run(client, "tidy up", "kitchen")
    assert done["status"] == "success", done.get("reason")
    events = [e["event"] for e in done["transcript"]]
    assert "pick" in events and "place" in events and "say" not in events
    placed = [(e["object"], e["zone"]) for e in done["transcript"] if e["event"] == "place"]
    assert placed == [("bowl", "table"), ("glass", "table")]

    # the table already set, the sink empty -> the robot only says so
    laid = {"world": "kitchen", "zones": {
        "sink": {"objects": []},
        "table": {"objects": [obj("bowl", "bowl", BOWL_T), obj("glass", "glass", GLASS_T)]}}}
    done = run(client, "tidy up", laid, max_time=30)
    assert done["status"] == "success"
    assert [e["text"] for e in done["transcript"] if e["event"] == "say"] == [
        "the table is set"]
    assert not any(e["event"] in ("pick", "place") for e in done["transcript"])


def test_the_lab_door_has_a_state_a_scenario_can_change(client, auth):
    teach(client, auth, "lab", "When I say check the door",
          "if the door is open, say the door is open. Otherwise, say the door is shut",
          "Thank you")
    said = lambda world: [e["text"] for e in run(client, "check the door", world, 20)[  # noqa
        "transcript"] if e["event"] == "say"]
    assert said("lab") == ["the door is open"]
    assert said({"world": "lab", "doors": {"door": {"open": False}}}) == ["the door is shut"]
    r = client.post("/run", json={"activity": "check the door", "world": {
        "world": "lab", "doors": {"door": {"open": "yes"}}}})
    assert r.status_code == 422 and "world.doors.door" in r.json()["detail"]


def test_a_condition_the_robot_cannot_perceive_is_refused_with_the_kinds(client, auth):
    replies = teach(client, auth, "kitchen", "When I say wait for rain",
                    "if it is raining, say take an umbrella")
    refusal = replies[1][0]
    assert refusal.startswith("I do not know how to check 'it is raining'. I can check:")
    for kind in ("you see NAME", "the door is open / closed", "the OBJECT is on / in the ZONE",
                 "you are holding OBJECT"):
        assert kind in refusal
    assert client.get("/activities/wait for rain").status_code == 404  # nothing stored
