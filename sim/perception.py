"""Evaluating a task's conditions on the sensors (seed 000 section VI, StateChecker(a)).

A :class:`~kb.structures.Condition` is ``(predicate, subject, negated)``:

* ``sees`` -- "you see Kevin": the person is in line of sight and within sight range;
* ``present`` -- "Kevin is here / there / around": the robot sees them within the "here"
  radius (see :mod:`sim.world`). Reading chosen: the paper's robot knows of people only
  through its cameras, so presence needs sight too;
* the subject ``someone`` (also "anyone", "somebody") is any person;
* ``door_open`` -- "the door is open": the door's state in the scenario (``"doors": {NAME:
  {"open": bool}}``, ``sensors.extra["doors"]``); "door" names the world's door when it has
  one; a door the world does not have is not open;
* ``in_zone`` -- "the cup is on the table", "there are dishes in the sink": an object of the
  zone state the robot perceives (seed 001 section III, ``sensors.extra["zones"]``, filled by
  :mod:`sim.manipulation`), matched by id or type; plurals and a few kinds ("dishes",
  "anything") name several types. Reading chosen: an object the robot holds is in no zone;
* ``holding`` -- "you are holding the cup": the object in the gripper, by id or type.
"""

from __future__ import annotations

from kb.structures import Condition
from sim.activity import Sensors

ANYONE = {"someone", "somebody", "anyone", "anybody", "a person", "someone else"}


#: words that name several object types ("there are dishes in the sink")
KINDS = {"dishes": {"bowl", "plate", "glass", "cup", "mug", "dish", "saucer"},
         "dish": {"bowl", "plate", "glass", "cup", "mug", "dish", "saucer"},
         "cutlery": {"knife", "fork", "spoon"}, "fruit": {"orange", "apple", "banana"}}
ANYTHING = {"anything", "something", "objects", "things", "stuff", "object", "thing"}


def _singular(word: str) -> str:
    for tail, repl in (("ies", "y"), ("sses", "ss"), ("ches", "ch"), ("shes", "sh"),
                       ("oes", "o"), ("s", "")):
        if word.endswith(tail) and len(word) > len(tail) + 1:
            return word[: len(word) - len(tail)] + repl
    return word


def object_matches(subject: str, oid: str, otype: str) -> bool:
    """Whether the object ``oid`` of type ``otype`` is what ``subject`` names."""
    want = " ".join(subject.casefold().split())
    if want in ANYTHING:
        return True
    names = {oid.casefold(), otype.casefold()}
    if want in names or _singular(want) in names:
        return True
    last = want.split()[-1] if want else ""
    kinds = KINDS.get(want) or KINDS.get(last)
    return bool(kinds and otype.casefold() in kinds) or _singular(last) in names


def _door_open(name: str, sensors: Sensors) -> bool:
    doors = sensors.extra.get("doors") or {}
    want = " ".join(name.casefold().split())
    for door, is_open in doors.items():
        if door.casefold() == want:
            return bool(is_open)
    if want.endswith("door") and len(doors) == 1:
        return bool(next(iter(doors.values())))
    return False


def _in_zone(condition: Condition, sensors: Sensors) -> bool:
    zones = sensors.extra.get("zones") or {}
    want = condition.zone.casefold()
    state = next((z for name, z in zones.items() if name.casefold() == want), None)
    if state is None:
        return False
    return any(object_matches(condition.subject, o.id, o.type) for o in state.objects)


def _holding(condition: Condition, sensors: Sensors) -> bool:
    if sensors.holding is None:
        return False
    otype = (sensors.extra.get("object_types") or {}).get(sensors.holding, "")
    return object_matches(condition.subject, sensors.holding, otype)


def holds(condition: Condition, sensors: Sensors) -> bool:
    """Whether ``condition`` is true on this tick's ``sensors``."""
    world = {"door_open": lambda: _door_open(condition.subject, sensors),
             "in_zone": lambda: _in_zone(condition, sensors),
             "holding": lambda: _holding(condition, sensors)}.get(condition.predicate)
    if world is not None:
        return world() != condition.negated
    subject = condition.subject.strip().casefold()
    if subject in ANYONE:
        seen = list(sensors.people.values())
    else:
        one = sensors.person(condition.subject)
        seen = [one] if one is not None else []
    if condition.predicate == "present":
        value = any(p.near for p in seen)
    else:
        value = bool(seen)
    return value != condition.negated


def witnesses(condition: Condition, sensors: Sensors) -> frozenset[str]:
    """The people who make a positive "someone" condition true on this tick (casefolded
    names); for any other condition, ``{"*"}`` when it holds and the empty set when not.

    Contingencies use it to fire again for each newcomer: "meanwhile if you see someone"
    greets a second person who comes into view while the first is still there.
    """
    subject = condition.subject.strip().casefold()
    if subject in ANYONE and not condition.negated:
        return frozenset(p.name.casefold() for p in sensors.people.values()
                         if condition.predicate == "sees" or p.near)
    return frozenset({"*"}) if holds(condition, sensors) else frozenset()


def describe(condition: Condition) -> str:
    if condition.text:
        return condition.text
    verb = {"sees": "you see {}", "present": "{} is here", "door_open": "the {} is open",
            "in_zone": "the {} is in the " + condition.zone,
            "holding": "you are holding the {}"}[condition.predicate]
    text = verb.format(condition.subject)
    return ("not " + text) if condition.negated else text
