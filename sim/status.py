"""What an activity reports after each tick (seed 000, section III: the *status* flag).

Modelled on py_trees' ``common.Status``: a string enum, so a status prints and serialises as
itself. Expected failure -- a person who is not there, a goal that cannot be reached, a todolist
item out of tries -- is the value :attr:`Status.FAILURE`, never an exception.
"""

from __future__ import annotations

from enum import Enum


class Status(str, Enum):
    """The status flag of ``(status, command) = activity(sensors, command)``."""

    SUCCESS = "SUCCESS"
    """The activity reached its goal; a task follows the item's success link."""

    FAILURE = "FAILURE"
    """The activity ended without reaching its goal; a task follows the failure link."""

    RUNNING = "RUNNING"
    """The activity has not finished; call it again on the next tick."""

    INVALID = "INVALID"
    """Not started yet, or halted from outside (preempted) before it finished."""

    @property
    def word(self) -> str:
        """The transcript's word for a final status: ``success`` or ``fail``."""
        return {Status.SUCCESS: "success", Status.FAILURE: "fail"}.get(self, self.value.lower())
