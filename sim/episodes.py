"""One run in the arena, and what it produced (seed 002 sections 2 and 4.1).

:class:`Episode` is what a demonstration (:func:`sim.human_teacher.human_teaches`,
:func:`sim.robot_teacher.robot_teaches`) or a run produces; :func:`run_network` is the robot
running a learned network on its own, with reactive obstacle avoidance, as ``POST /run`` does
-- how section 4.1 validates a learned representation "by having the robot perform it" and
how its base case runs one network ten times (:mod:`sim.experiments`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

from kb.structures import BehaviorNetwork
from reasoning.behavior_network import Learned
from sim.activity import ActivitySelector
from sim.arena import furnish
from sim.behaviors import AvoidObstacles
from sim.network_executor import NetworkActivity
from sim.scenario import Scenario, scenario_from
from sim.world import TICK, World


@dataclass
class Episode:
    """What one demonstration or run produced."""

    status: str  # "success", "fail", "timeout"
    sim_time: float
    wall_time: float
    trace: dict | None = None
    learned: Learned | None = None
    paths: dict[str, list[tuple[float, float]]] = field(default_factory=dict)
    transcript: list[dict] = field(default_factory=list)
    signals: list[tuple[float, str]] = field(default_factory=list)
    objects: dict[str, tuple[float, float, float]] = field(default_factory=dict)  # at the end

    @property
    def network(self) -> BehaviorNetwork | None:
        return self.learned.network if self.learned else None

    @property
    def reason(self) -> str | None:
        """Why a run ended as it did (its ``task_end``'s reason), if it said."""
        ends = [e for e in self.transcript if e.get("event") == "task_end"]
        return ends[-1].get("reason") if ends else None


def target_names(scenario: Scenario) -> list[str]:
    """The names of a scenario's coloured targets (what a learner's Tracks watch)."""
    return [t.name for t in scenario.targets]


def world_for(scenario, seed: int, props: bool = True) -> World:
    """A world from a SCENARIO dict, a built-in world's name or a validated Scenario; with
    ``props`` the arena's box and stand are added unless the scenario has them
    (:func:`sim.arena.furnish`)."""
    sc = scenario if isinstance(scenario, Scenario) else scenario_from(scenario)
    w = World(sc, seed=seed)
    if props:
        furnish(w)
    return w


def draw(world: World, picture, paths: dict) -> float:
    """Draw the top view when asked for; the seconds drawing took (left out of a run's)."""
    if picture is None:
        return 0.0
    from sim.arena import top_view_png  # matplotlib, only when drawing
    t0 = time.perf_counter()
    top_view_png(world, picture, paths)
    return time.perf_counter() - t0


def run_network(network: BehaviorNetwork, scenario_dict, props: bool = True,
                seed: int = 0, max_time: float = 200.0, noise: tuple[float, float] = (0, 0),
                picture=None, world_hook: Callable[[World], None] | None = None) -> Episode:
    """The robot runs ``network`` on its own (with reactive obstacle avoidance), as POST /run
    does; ``noise`` is its tracker's (deg, m); ``world_hook(world)`` is called every tick (to
    change the world mid-run)."""
    wall = time.perf_counter()
    with world_for(scenario_dict, seed, props) as w:
        act = NetworkActivity(network, {"seed": seed, "angle_noise": noise[0],
                                        "distance_noise": noise[1],
                                        "targets": target_names(w.scenario)})
        selector = ActivitySelector()
        selector.start(act, 0)
        selector.start(AvoidObstacles(), 10)
        status, transcript, path = "timeout", [], []
        while w.t < max_time:
            sensors = w.sense()
            if world_hook is not None:
                world_hook(w)
            cmd = selector.tick(sensors)
            transcript += [{"t": round(sensors.t, 1), **e} for e in cmd.events]
            w.act(cmd)
            path.append(sensors.pose[:2])
            done = [s for a, s in selector.finished if a is act]
            if done:
                status = done[0].word
                break
            w.step(TICK)
        wall += draw(w, picture, {"robot": path})
        sim_time = w.t
        objects = dict(w.sense().objects)
    return Episode(status, sim_time, time.perf_counter() - wall, paths={"robot": path},
                   transcript=transcript, signals=list(act.signals), objects=objects)
