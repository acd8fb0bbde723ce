"""Evaluating a task's conditions on the sensors (seed 000 section VI, StateChecker(a)).

A :class:`~kb.structures.Condition` is ``(predicate, subject, negated)``:

* ``sees`` -- "you see Kevin": the person is in line of sight and within sight range;
* ``present`` -- "Kevin is here / there / around": the robot sees them within the "here"
  radius (see :mod:`sim.world`). Reading chosen: the paper's robot knows of people only
  through its cameras, so presence needs sight too;
* the subject ``someone`` (also "anyone", "somebody") is any person.
"""

from __future__ import annotations

from kb.structures import Condition
from sim.activity import Sensors

ANYONE = {"someone", "somebody", "anyone", "anybody", "a person", "someone else"}


def holds(condition: Condition, sensors: Sensors) -> bool:
    """Whether ``condition`` is true on this tick's ``sensors``."""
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
    verb = {"sees": "you see {}", "present": "{} is here"}[condition.predicate]
    text = verb.format(condition.subject)
    return ("not " + text) if condition.negated else text
