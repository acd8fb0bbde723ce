"""The learner's side of a demonstration: its behaviors watching, turned into a TRACE (seed
002 section 3.1).

A learner's behaviors (:mod:`sim.goal_behaviors`, in observing mode: no goal parameters) keep
reporting whether their effects hold; every tick becomes one frame of a TRACE -- the JSON
shape ``POST /networks`` takes -- so the simulator and the HTTP surface share one learning
algorithm (:func:`reasoning.behavior_network.learn_network`).
"""

from __future__ import annotations

from sim.activity import Sensors
from sim.goal_behaviors import Drop, GoalBehavior, Perceiver, PickUp, Track
from sim.world import TICK


class Learner:
    """A robot's behaviors watching (no goals), turned into TRACE frames."""

    def __init__(self, targets, objects=("box",), seed: int = 0, angle_noise: float = 0.0,
                 distance_noise: float = 0.0) -> None:
        self.behaviors: list[GoalBehavior] = [Track(f"Track({t})") for t in sorted(targets)]
        for o in objects:
            self.behaviors += [PickUp(f"PickUp({o})"), Drop(f"Drop({o})")]
        self.perceiver = Perceiver(targets, seed, angle_noise, distance_noise)
        self.frames: list[dict] = []

    def observe(self, sensors: Sensors, salient: bool, occluders=()) -> dict:
        obs = self.perceiver.observe(sensors, extra_occluders=list(occluders))
        effects, params = {}, {}
        for b in self.behaviors:
            holds = b.effects(obs)
            effects[b.behavior] = holds
            if holds:
                seen = b.observed(obs)
                if seen:
                    params[b.behavior] = seen
        frame = {"t": round(sensors.t, 3), "effects": effects, "params": params,
                 "salient": bool(salient)}
        self.frames.append(frame)
        return frame

    def trace(self) -> dict:
        return {"dt": TICK, "frames": self.frames}


