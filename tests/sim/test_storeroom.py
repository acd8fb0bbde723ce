"""Every behavior in use (issue #14 item 7): the built-in ``storeroom`` has a door and a crate
to push; "clear the way" opens the door (OpenDoor), pushes the crate (Push) and drives on,
end to end through POST /run."""

from __future__ import annotations

from sim.worlds.storeroom import clear_the_way


def test_clear_the_way_opens_the_door_and_pushes_the_crate(client):
    client.app.state.kb.save(clear_the_way())
    r = client.post("/run", json={"activity": "clear the way", "world": "storeroom",
                                  "max_time": 150})
    body = r.json()
    assert body["status"] == "success", body.get("reason")
    ends = {e["event"]: e["status"] for e in body["transcript"] if e["event"].endswith("_end")}
    assert ends["opendoor_end"] == "success" and ends["push_end"] == "success"
    names = [e["event"] for e in body["transcript"]]
    assert names.index("opendoor") < names.index("push") < len(names) - 1


def test_the_closed_storeroom_door_opens_under_a_push_and_reads_open():
    from sim.activity import Command
    from sim.scenario import scenario_from
    from sim.world import World
    with World(scenario_from({"world": "storeroom", "robot": {"at": "doorway"}})) as w:
        assert w.door_open("door") is False
        for _ in range(60):
            c = Command()
            c.drive(0.3, 0.0, "test")
            w.act(c)
            w.step(0.1)
        assert w.door_open("door") is True


def test_a_prop_in_a_scenario_is_validated(client):
    r = client.post("/run", json={"activity": "say", "params": {"text": "hi"}, "world": {
        "world": "storeroom", "props": [{"name": "crate", "shape": "cone", "at": [1, 1, 0],
                                         "size": [1]}]}})
    assert r.status_code == 422 and "world.props[0].shape" in r.json()["detail"]
