"""The vocal-command session that segments one demonstration (seed 001, section III and V-A).

The teacher drives learning with five commands (the support primitives P^S, eq. 1):

``Hello``            start: the robot greets and tracks the teacher (the "recognition handshake").
``Follow me``        the robot follows the teacher to a zone of interest ...
``Stop``             ... and stores it there: the next snapshot is that zone's initial state.
``Watch``            the robot looks at a zone after a change; the next snapshot is its new state,
                     and the Pick/Place steps are inferred at once
                     (:func:`reasoning.task_map.infer_steps`).
``Completed``        end: the task map is built (steps + final state of every zone).

:class:`DemonstrationSession` is a small deterministic state machine: :meth:`command` takes an
utterance, :meth:`snapshot` takes the ZONE STATE perceived when the robot looks, and
:meth:`result` gives the :class:`~kb.structures.TaskMap`. It does no I/O (the CLI and the service
feed it). Readings chosen (``docs/taskmaps.md``):

* during "Follow me / Stop" a snapshot names the zone(s) just shown; zones shown this way are the
  zones of interest, and a "Watch" snapshot naming any other zone is rejected;
* zones may be shown (Follow me / Stop) only before the first "Watch" (the paper shows them in
  the initial phase);
* commands are matched case-insensitively, ignoring end punctuation; an unknown utterance or a
  command out of order raises :class:`ValidationError` saying what is expected next, and leaves
  the session unchanged.
"""

from __future__ import annotations

import copy
from typing import Any

from kb.structures import Step, TaskMap, ZoneState, normalize_label, zones_from_dict
from ontology.errors import ValidationError
from reasoning.task_map import POSITION_TOLERANCE, Zones, infer_steps, learn_task_map

COMMANDS = ("hello", "follow me", "stop", "watch", "completed")

#: session states, in the order a demonstration goes through them
STATES = ("idle", "greeted", "following", "showing", "ready", "watching", "completed")


class DemonstrationSession:
    """Commands in, snapshots in, a task map out (seed 001 section III)."""

    def __init__(self, label: str, tolerance: float = POSITION_TOLERANCE) -> None:
        self.label = label
        self.tolerance = tolerance
        self.state = "idle"
        self.zones: Zones = {}  # the zones of interest, with their initial state
        self.current: Zones = {}
        self.steps: list[Step] = []
        self.snapshots: list[Zones] = []  # [initial, after each Watch]
        self.log: list[str] = []

    # ------------------------------------------------------------------ commands
    def command(self, text: str) -> str:
        """Handle one vocal command; return what the robot says."""
        cmd = normalize_label(text)
        if cmd not in COMMANDS:
            raise ValidationError(f"command: {text!r} is not one of Hello, Follow me, Stop, "
                                  f"Watch, Completed; {self.expected()}")
        allowed = {
            "idle": ("hello",),
            "greeted": ("follow me",),
            "following": ("stop",),
            "showing": (),
            "ready": ("follow me", "watch", "completed") if not self.snapshots else ("watch",
                                                                                 "completed"),
            "watching": (),
            "completed": (),
        }[self.state]
        if cmd not in allowed:
            raise ValidationError(f"command: {text!r} is out of order; {self.expected()}")
        if cmd == "hello":
            self.state = "greeted"
            reply = "Hello. I am tracking you; show me the zones of interest."
        elif cmd == "follow me":
            self.state = "following"
            reply = "I am following you."
        elif cmd == "stop":
            self.state = "showing"
            reply = "Stopped. I am looking at this zone."
        elif cmd == "watch":
            self.state = "watching"
            reply = "I am watching."
        else:
            self.result()  # raises (and changes nothing) when nothing was demonstrated
            self.state = "completed"
            reply = f"Completed. I learned {self.label!r} in {len(self.steps)} steps."
        self.log.append(f"teacher: {text}")
        self.log.append(f"robot: {reply}")
        return reply

    def expected(self) -> str:
        """What the session waits for, in words (used in error messages)."""
        return {
            "idle": "say Hello first",
            "greeted": "say Follow me to show a zone of interest",
            "following": "say Stop at the zone of interest",
            "showing": "send the zone state the robot sees here",
            "ready": ("say Follow me (another zone), Watch (after a change) or Completed"
                      if not self.snapshots else "say Watch after a change, or Completed"),
            "watching": "send the zone state the robot sees now",
            "completed": "the demonstration is over",
        }[self.state]

    # ------------------------------------------------------------------ perception
    def snapshot(self, zones: Any) -> list[Step]:
        """The ZONE STATE perceived after Stop or Watch; returns the steps it adds."""
        if self.state not in ("showing", "watching"):
            raise ValidationError(f"snapshot: not expected now; {self.expected()}")
        where = f"snapshots[{len(self.snapshots) + 1 if self.state == 'watching' else 0}]"
        snap = zones if (isinstance(zones, dict) and all(isinstance(v, ZoneState)
                                                          for v in zones.values())) \
            else zones_from_dict(zones, where)
        if not snap:
            raise ValidationError(f"{where}: names no zone")
        if self.state == "showing":
            for zone in snap:
                if zone in self.zones:
                    raise ValidationError(f"{where}.{zone}: zone {zone!r} was already shown")
            trial = dict(self.zones, **copy.deepcopy(snap))
            self._check_ids(trial, where)
            self.zones = trial
            self.current = copy.deepcopy(trial)
            self.state = "ready"
            return []
        for zone in snap:
            if zone not in self.zones:
                raise ValidationError(f"{where}.{zone}: unknown zone {zone!r}; the zones of "
                                      f"interest shown are {', '.join(sorted(self.zones))}")
        trial = dict(self.current, **snap)
        self._check_ids(trial, where)
        steps, new_state = infer_steps(self.current, snap, self.tolerance)
        self.current = new_state
        self.steps.extend(steps)
        self.snapshots.append(copy.deepcopy(snap))
        self.state = "ready"
        return steps

    @staticmethod
    def _check_ids(zones: Zones, where: str) -> None:
        seen: dict[str, str] = {}
        for zone, state in zones.items():
            for o in state.objects:
                if o.id in seen and seen[o.id] != zone:
                    raise ValidationError(f"{where}.{zone}: object id {o.id!r} is also in zone "
                                          f"{seen[o.id]!r}")
                seen[o.id] = zone

    # ------------------------------------------------------------------ the result
    def result(self) -> TaskMap:
        """The learned task map (raises :class:`ValidationError` if nothing changed)."""
        if not self.zones:
            raise ValidationError("demonstration: no zone of interest was shown "
                                  "(say Follow me, then Stop at the zone)")
        return learn_task_map(self.label, [self.zones] + self.snapshots, self.tolerance)
