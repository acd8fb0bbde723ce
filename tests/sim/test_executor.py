"""Executor semantics (seed 000 IV-B/IV-C, docs/executor.md) on the real robot in small worlds."""

from __future__ import annotations

import pytest

from kb import KnowledgeBase
from kb.structures import Condition, Contingency, Task, TaskItem, Todolist, TodoItem
from ontology.errors import NotFoundError
from sim import executors
from sim.activity import Activity, ActivityList, Command, Sensors
from sim.behaviors import Goto, Say
from sim.runner import run
from sim.status import Status

CORRIDOR = {"locations": {"a": [0.0, 0.0], "b": [4.0, 0.0], "c": [0.0, 3.0]},
            "robot": {"at": "a"}}


def world(*people):
    return {**CORRIDOR, "people": list(people)}


def say(i, text, **kw):
    return TaskItem(i, activity="say", params={"text": text}, **kw)


@pytest.fixture(scope="module")
def kb(tmp_path_factory):
    with KnowledgeBase.open(tmp_path_factory.mktemp("exe") / "kb.sqlite3") as store:
        yield store


def said(result):
    return [e["text"] for e in result.events("say")]


def test_linear_task_succeeds_by_default(kb):
    r = run(kb, Task("two words", [say("1", "one", on_success="2"), say("2", "two")]),
            world(), max_time=20)
    assert r.status == "success" and said(r) == ["one", "two"]
    assert r.transcript[0]["event"] == "task_start" and r.transcript[-1]["event"] == "task_end"


@pytest.mark.parametrize("node,status", [("exit", "success"), ("fail", "fail")])
def test_exit_and_fail_nodes_end_the_task(kb, node, status):
    t = Task("stop early", [say("1", "before", on_success="2"), TaskItem("2", node,
                                                                         on_success="3"),
                            say("3", "after")])
    r = run(kb, t, world(), max_time=20)
    assert r.status == status and said(r) == ["before"]


def test_failed_activity_follows_failure_link_or_fails_the_task(kb):
    linked = Task("lost", [TaskItem("1", activity="go to", params={"location": "nowhere"},
                                    on_success="2", on_failure="3"),
                           say("2", "arrived"), say("3", "I cannot find it")])
    r = run(kb, linked, world(), max_time=20)
    assert r.status == "success" and said(r) == ["I cannot find it"]
    unlinked = Task("lost again", [TaskItem("1", activity="go to",
                                            params={"location": "nowhere"}, on_success="2"),
                                   say("2", "arrived")])
    r = run(kb, unlinked, world(), max_time=20)
    assert r.status == "fail" and said(r) == []


def test_unknown_label_at_run_time_fails_the_item(kb):
    t = Task("dance first", [TaskItem("1", activity="do a dance", on_failure="2"),
                             say("2", "I do not know how to dance")])
    r = run(kb, t, world(), max_time=20)
    err = r.events("error")
    assert err and err[0]["activity"] == "do a dance"
    assert r.status == "success" and said(r) == ["I do not know how to dance"]


def test_bad_params_at_run_time_fail_the_item(kb):
    t = Task("odd check", [TaskItem("1", activity="check", params={"condition": "sunny"},
                                    on_failure="2"), say("2", "I cannot check that")])
    r = run(kb, t, world(), max_time=20)
    assert r.events("error")[0]["detail"].startswith("params.condition")
    assert r.status == "success" and said(r) == ["I cannot check that"]


def test_if_branches_on_the_state_checker(kb):
    t = Task("greet", [TaskItem("1", "if", condition=Condition("sees", "Kevin"),
                                on_success="2", on_failure="3"),
                       say("2", "hi Kevin"), say("3", "intruder alert")])
    seen = run(kb, t, world({"name": "Kevin", "at": [3, 1], "from": 0}), max_time=10)
    unseen = run(kb, t, world({"name": "Kevin", "at": [3, 1], "from": 50}), max_time=10)
    assert said(seen) == ["hi Kevin"] and said(unseen) == ["intruder alert"]


def test_enabling_precondition_checked_once_before_the_activity(kb):
    t = Task("go if allowed", [TaskItem("1", activity="go to", params={"location": "b"},
                                        enabling=[Condition("sees", "Kevin")], on_failure="2"),
                               say("2", "Kevin did not come")])
    # Kevin is seen at the start and leaves after 1 s: the Goto still completes
    r = run(kb, t, world({"name": "Kevin", "at": [1, 2], "from": 0, "until": 1}), max_time=40)
    assert r.status == "success" and said(r) == []
    assert [e["status"] for e in r.events("goto_end")] == ["success"]
    r = run(kb, t, world(), max_time=40)
    assert said(r) == ["Kevin did not come"] and not r.events("goto")


def test_permanent_precondition_stops_a_while_loop_mid_activity(kb):
    here = Condition("present", "Kevin", negated=True, text="Kevin is not here")
    t = Task("pace", [
        TaskItem("1", "while", condition=here, on_success="2", on_failure="4"),
        TaskItem("2", activity="go to", params={"location": "b"}, permanent=[here],
                 on_success="3"),
        TaskItem("3", activity="go to", params={"location": "a"}, permanent=[here],
                 on_success="1"),
        say("4", "hello Kevin"),
    ])
    # Kevin steps up beside the corridor at t = 4 s, while the robot is driving to b
    r = run(kb, t, world({"name": "Kevin", "at": [2.5, 1.5], "from": 4}), max_time=60)
    pre = r.events("precondition")
    assert pre and pre[0]["kind"] == "permanent" and 4.0 <= pre[0]["t"] <= 4.3
    assert r.events("goto_end") == []  # the Goto never finished: it was halted
    assert said(r) == ["hello Kevin"] and r.status == "success"
    assert r.sim_time < 10


def test_todolist_retries_until_out_of_tries(kb):
    ask = Task("ask Zoe", [TaskItem("1", activity="ask", params={"person": "Zoe",
                                                                 "text": "help"})])
    kb.save(ask)
    kb.save(Task("greet", [say("1", "hello")]))
    todo = Todolist("chores", [TodoItem("ask Zoe"), TodoItem("greet")], max_num_tries=3)
    r = run(kb, todo, world(), max_time=30)
    assert r.status == "fail"
    assert [(e["activity"], e["attempt"]) for e in r.events("retry")] == [("ask Zoe", 2),
                                                                         ("ask Zoe", 3)]
    assert said(r) == ["hello"]  # the succeeded item is not repeated
    end = r.transcript[-1]
    assert end["event"] == "task_end" and end["failed"] == ["ask Zoe"]


def test_todolist_round_robin_order(kb):
    kb.save(Task("say a", [say("1", "a")]))
    kb.save(Task("say b", [say("1", "b")]))
    r = run(kb, Todolist("letters", [TodoItem("say a"), TodoItem("say b")]), world(),
            max_time=20)
    assert r.status == "success" and said(r) == ["a", "b"]


def test_contingency_without_resume_ends_the_task(kb):
    t = Task("drive unless watched", [TaskItem("1", activity="go to", params={"location": "b"},
                                               on_success="2"), say("2", "arrived")],
             contingencies=[Contingency(Condition("sees", "someone"), "say",
                                        {"text": "I am being watched"}, resume=False)])
    r = run(kb, t, world({"name": "Paul", "at": [2, 2], "from": 2}), max_time=40)
    assert said(r) == ["I am being watched"]
    assert r.status == "success" and r.sim_time < 6
    assert not [e for e in r.events("goto_end") if e["status"] == "success"]


def test_contingency_is_edge_triggered_and_resumes(kb):
    t = Task("drive", [TaskItem("1", activity="go to", params={"location": "b"})],
             contingencies=[Contingency(Condition("sees", "Paul"), "say", {"text": "hi Paul"})])
    # Paul is in view from t = 1 s for the whole drive: one greeting, then the Goto resumes
    r = run(kb, t, world({"name": "Paul", "at": [2, 2.5], "from": 1}), max_time=40)
    assert said(r) == ["hi Paul"]
    assert [e["event"] for e in r.transcript if e["event"] in ("interrupt", "resume")] == \
        ["interrupt", "resume"]
    assert r.status == "success" and r.events("goto_end")[0]["status"] == "success"


def test_someone_contingency_fires_again_for_a_newcomer(kb):
    t = Task("watch", [TaskItem("1", activity="go to", params={"location": "b"})],
             contingencies=[Contingency(Condition("sees", "someone"), "sound the alert")])
    kb.save(Task("sound the alert", [
        TaskItem("1", "if", condition=Condition("sees", "Kevin"), on_success="2",
                 on_failure="3"), say("2", "hi Kevin"), say("3", "intruder alert")]))
    # Kevin stays in view; Paul joins him at 3 s: a second alert (Kevin is still seen, so
    # "sound the alert" greets Kevin again -- its if sees Kevin first)
    r = run(kb, t, world({"name": "Kevin", "at": [1, 2.5], "from": 1},
                         {"name": "Paul", "at": [3, 2.5], "from": 3}), max_time=40)
    fired = [e["t"] for e in r.events("interrupt")]
    assert len(fired) == 2 and 1.0 <= fired[0] <= 1.2 and 3.0 <= fired[1] <= 3.2
    assert r.status == "success"


def test_contingency_ends_when_its_event_is_over(kb):
    t = Task("drive", [TaskItem("1", activity="go to", params={"location": "b"})],
             contingencies=[Contingency(Condition("sees", "Paul"), "follow", {"person": "Paul"})])
    # Follow never ends by itself; Paul leaving at 4 s ends it and the drive resumes
    r = run(kb, t, world({"name": "Paul", "at": [2, 2.5], "from": 1, "until": 4}), max_time=40)
    res = r.events("resume")
    assert res and 4.0 <= res[0]["t"] <= 4.3
    assert r.status == "success"


def test_max_time_gives_timeout(kb):
    loop = Task("forever", [TaskItem("1", activity="go to", params={"location": "b"},
                                     on_success="2"),
                            TaskItem("2", activity="go to", params={"location": "a"},
                                     on_success="1")])
    r = run(kb, loop, world(), max_time=15)
    assert r.status == "timeout" and r.sim_time == pytest.approx(15, abs=0.15)


# ----------------------------------------------------------------------------- the registry


def test_resolve_behaviors_by_tbox_label_and_stored_activities(kb):
    assert isinstance(executors.resolve(kb, "go to", {"location": "b"}), Goto)
    assert isinstance(executors.resolve(kb, "Say", {"text": "x"}), Say)
    kb.save(Task("say hello", [say("1", "hello")]))
    act = executors.resolve(kb, "Say hello")
    assert act.name == "task" and act.label == "say hello"
    with pytest.raises(NotFoundError, match="sing a song"):
        executors.resolve(kb, "sing a song")
    # a TBox behavior without an executor is named as such
    with pytest.raises(NotFoundError, match="no executor"):
        executors.resolve(kb, "LocateDemonstrator")


def test_register_a_new_kind(kb):
    class Done(Activity):
        def update(self, sensors, command):
            command.emit("done")
            return Status.SUCCESS

    executors.kinds()  # every sim module registered, so the real taskmap executor is put back
    saved = executors._KINDS.get("taskmap")
    executors.register("taskmap", lambda s, params, resolve: Done(s.label))
    try:
        from kb import examples
        r = run(kb, examples.set_the_table(), world(), max_time=5)
        assert r.status == "success" and r.events("done")
    finally:
        if saved is None:
            executors._KINDS.pop("taskmap", None)
        else:
            executors._KINDS["taskmap"] = saved


def test_activity_list_passes_one_command_in_priority_order():
    seen = []

    class Drive(Activity):
        def update(self, sensors, command):
            command.drive(0.4, 0.3, "drive")
            return Status.RUNNING

    class Guard(Activity):
        def update(self, sensors, command):
            seen.append((command.v, command.w))  # sees the lower priority's request
            command.v = 0.0
            return Status.SUCCESS

    lst = ActivityList()
    lst.add(Guard("guard"), priority=10)
    lst.add(Drive("drive"), priority=0)
    command, results = lst.tick(Sensors())
    assert seen == [(0.4, 0.3)] and command.v == 0.0 and command.w == 0.3
    assert [s for _, s in results] == [Status.RUNNING, Status.SUCCESS]


def test_lifecycle_hooks_are_called_when_documented():
    calls = []

    class Probe(Activity):
        def initialise(self):
            calls.append("init")

        def update(self, sensors, command):
            calls.append("update")
            return Status.RUNNING if calls.count("update") < 3 else Status.SUCCESS

        def terminate(self, new_status):
            calls.append(new_status.value)

    a = Probe()
    for _ in range(3):
        a(Sensors(), Command())
    assert calls == ["init", "update", "update", "update", "SUCCESS"]
    calls.clear()
    a(Sensors(), Command())
    a.halt()
    assert calls == ["init", "update", "INVALID"]
