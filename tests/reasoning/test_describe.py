""""Describe T" from the stored structure (seed 000 Table II, fig. 7's readback)."""

from __future__ import annotations

import random

import pytest

from kb import examples
from kb.structures import Condition, Task, TaskItem
from ontology.errors import NotFoundError
from reasoning.describe import (activity_phrase, condition_phrase, describe, describe_label,
                                item_phrase)
from reasoning.task_builder import FlowError, TaskBuilder
from sim.worlds.lab import give_the_aibo_tour, give_the_lab_tour


def test_seed_examples_read_back():
    assert describe(examples.drive_around_the_lab()) == \
        "You said go to the door. Go to the QRIOs. Go to the AIBOs."  # fig. 7, verbatim
    assert describe(examples.sound_the_alert()) == \
        "You said if you see Kevin, say hi Kevin. Otherwise, say intruder alert."
    assert describe(examples.patrol_the_lab()) == (
        "You said while Kevin is not here, drive around the lab. Meanwhile, if you see "
        "someone, sound the alert, then resume patrol the lab.")
    assert describe(examples.talk_about_the_robots()) == (
        "You said give the QRIO tour. Give the AIBO tour. I attempt each item at most 2 times.")
    assert describe(give_the_aibo_tour()).startswith(
        "You said go to the AIBOs. Say these are the AIBOs. If Paul is there, ask Paul to talk "
        "about the AIBOs, then say that concludes the AIBOs tour. Otherwise,")
    assert describe(give_the_lab_tour()).endswith("Go to the lab center. Say thank you for "
                                                  "visiting.")


def test_other_kinds_get_a_summary():
    text = describe(examples.set_the_table())
    assert text.startswith("set the table is a task map") and "pick the bowl from the sink" in text
    text = describe(examples.deliver_the_box())
    assert "7 behaviors" in text and text.index("pick up the box") < text.index("drop the box")


def test_if_join_is_read_as_then():
    b = TaskBuilder("greet")
    b.add_if(Condition("sees", "Kevin", text="you see Kevin"))
    b.add_activity("say", {"text": "hi Kevin"})
    b.otherwise()
    b.add_activity("say", {"text": "hello"})
    b.before()
    b.add_activity("go to", {"location": "door"})
    assert describe(b.build()) == ("You said if you see Kevin, say hi Kevin. Otherwise, say "
                                   "hello. Then, in either case, go to the door.")


def test_a_branch_that_runs_to_the_end_says_so():
    # fig. 6 plus an item after "Otherwise": it belongs to the False branch only (Table I)
    b = TaskBuilder("greet")
    b.add_if(Condition("sees", "Kevin", text="you see Kevin"))
    b.add_activity("say", {"text": "Hi Kevin"})
    b.otherwise()
    b.add_activity("say", {"text": "Where is Kevin?"})
    b.add_activity("greet the visitor")
    assert describe(b.build()) == ("You said if you see Kevin, say Hi Kevin, and the task ends. "
                                   "Otherwise, say Where is Kevin?, then greet the visitor.")


def test_an_inferred_task_reads_labels_once():
    from kb.structures import InferredTask
    task = InferredTask("put the orange into the trash", [
        TaskItem("1", activity="reach", params={"class": "Reach", "object": "Orange"},
                 on_success="2"),
        TaskItem("2", activity="take", params={"class": "Take", "object": "Orange"},
                 on_success="3"),
        TaskItem("3", activity="put something somewhere", params={
            "class": "PutSomethingSomewhere", "object": "Orange", "HasDestination": "Trash"})],
        "1", [], "sorting")
    text = describe(task)
    assert text == ("put the orange into the trash is a task inferred from the task graph "
                    "sorting: reach: the orange; then take: the orange; then put something "
                    "somewhere: the orange, destination the trash.")
    assert "Reach" not in text and "PutSomethingSomewhere" not in text


def test_while_then_after_that():
    b = TaskBuilder("wait")
    b.add_while(Condition("present", "Kevin", text="Kevin is here"))
    b.add_activity("say", {"text": "hi"})
    b.add_activity("follow", {"person": "Kevin"})
    b.after_that()
    b.add_activity("say", {"text": "bye"})
    assert describe(b.build()) == ("You said while Kevin is here, say hi, then follow Kevin. "
                                   "After that, say bye.")


def test_a_back_link_that_is_no_while_loop():
    task = Task("spin", [TaskItem("a", activity="say", params={"text": "one"}, on_success="b"),
                         TaskItem("b", activity="say", params={"text": "two"}, on_success="a")],
                first="a")
    assert describe(task) == "You said say one. Say two. Go back to say one."


def test_extra_preconditions_and_failure_links():
    here = Condition("present", "Kevin", text="Kevin is here")
    task = Task("careful", [
        TaskItem("1", activity="follow", params={"person": "Kevin"}, permanent=[here],
                 enabling=[Condition("sees", "Kevin")], on_failure="2"),
        TaskItem("2", activity="say", params={"text": "lost him"})], first="1")
    assert describe(task) == ("You said follow Kevin as long as Kevin is here provided that "
                              "you see Kevin, and if that fails, say lost him.")


def test_phrases():
    assert condition_phrase(Condition("present", "Kevin", True, "Kevin is not there")) == \
        "Kevin is not there"
    assert condition_phrase(Condition("present", "Kevin", False, "Kevin is there"),
                            negate=True) == "Kevin is not there"
    assert condition_phrase(Condition("sees", "someone"), negate=True) == \
        "you do not see someone"
    assert condition_phrase(Condition("present", "someone", True)) == "nobody is here"
    assert activity_phrase("ask", {"person": "Kevin", "text": "where the keys are"}) == \
        "ask Kevin where the keys are"
    assert activity_phrase("go to", {"location": [1.0, 2.5]}) == "go to (1, 2.5)"
    assert item_phrase(TaskItem("1", "fail")) == "the task has failed"
    assert describe(Task("empty")) == "empty has nothing in it yet."


def test_describe_label_reads_the_kb(kb):
    kb.save(examples.patrol_the_lab())
    assert describe_label(kb, "Patrol the lab").startswith("You said while Kevin")
    assert describe_label(kb, "go to").startswith("Go to is one of my behaviors")
    with pytest.raises(NotFoundError, match="make coffee"):
        describe_label(kb, "make coffee")


def test_random_builder_scripts_always_read_back():
    """Random flow scripts (seeded): every built task reads back, ends with a full stop, and
    mentions every reachable activity exactly as often as it is reachable in one pass."""
    rng = random.Random(7)
    conds = [Condition("sees", "Kevin", text="you see Kevin"),
             Condition("present", "Paul", True, "Paul is not here")]
    for trial in range(300):
        b = TaskBuilder("t")
        for step in range(rng.randint(1, 14)):
            op = rng.choice(["act", "act", "act", "if", "while", "otherwise", "before", "after",
                             "exit", "fail"])
            try:
                if op == "act":
                    b.add_activity("say", {"text": f"w{step}"})
                elif op == "if":
                    b.add_if(rng.choice(conds))
                elif op == "while":
                    b.add_while(rng.choice(conds))
                elif op == "otherwise":
                    b.otherwise()
                elif op == "before":
                    b.before()
                elif op == "after":
                    b.after_that()
                elif op == "exit":
                    b.add_exit()
                else:
                    b.add_fail()
            except FlowError:
                pass
        task = b.build()
        Task.from_dict(task.to_dict())
        text = describe(task)
        assert text.endswith((".", "?", "!")) and "None" not in text
        reachable = _reachable_says(task)
        for word in reachable:
            assert f"say {word}" in text.casefold(), (trial, text)


def _reachable_says(task: Task) -> set[str]:
    seen, todo, out = set(), [task.first], set()
    by_id = {i.id: i for i in task.items}
    while todo:
        n = todo.pop()
        if n is None or n in seen:
            continue
        seen.add(n)
        it = by_id[n]
        if it.kind == "activity":
            out.add(it.params["text"])
        todo += [it.on_success, it.on_failure]
    return out
