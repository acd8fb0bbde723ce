"""The scripted human teacher of seed 002's demonstrations (section 3.1, figs. 4 and 6).

:func:`human_teaches` is one human-led demonstration (section 4.1): the person walks its
script, the learner robot follows it (:func:`sim.follow.follow`) and watches
(:class:`sim.learner.Learner`), and the TRACE it recorded is learned into a network
(:func:`reasoning.behavior_network.learn_network`).

:class:`HumanTeacher` is a person (a visual-only body, moved kinematically) who walks at
``WALK`` m/s and waits for the robot when it lags, hands the robot the box ("placed it between
the robot's grippers"), takes it back at the destination, and raises the saliency marker
("pay attention now") at the moments that matter. :func:`delivery_script` and
:func:`visiting_script` are the two demonstrations; :func:`jittered` moves their walking goals
a little (a person never walks the same path twice).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable

import pybullet as p

from reasoning.behavior_network import learn_network
from sim.activity import Command
from sim.behaviors import AvoidObstacles
from sim.episodes import Episode, draw, target_names, world_for
from sim.follow import follow
from sim.goal_behaviors import ARM_HOME, TEACHER_RADIUS
from sim.learner import Learner
from sim.world import TICK, World

WALK = 0.45  # m/s
WAIT_FOR_ROBOT = 2.2  # m: the teacher waits when the robot is farther behind


@dataclass
class Step:
    """One action of a scripted teacher: ``walk`` to ``at``, ``wait`` ``seconds``, ``cue`` (show
    the marker for ``seconds``), ``hand`` the object to the robot, ``take`` it (and put it down
    at ``at``)."""

    action: str
    at: tuple[float, float] | None = None
    seconds: float = 0.0
    obj: str = "box"


class HumanTeacher:
    """A scripted person who leads the robot; ``salient`` is true while the marker is up."""

    def __init__(self, world: World, start: tuple[float, float], script: list[Step]) -> None:
        self.world = world
        self.xy = start
        self.script = list(script)
        self.i = 0
        self.until: float | None = None
        self.salient = False
        self.path: list[tuple[float, float]] = [start]
        vis = p.createVisualShape(p.GEOM_CYLINDER, radius=TEACHER_RADIUS, length=1.7,
                                  rgbaColor=(0.2, 0.35, 0.9, 1), physicsClientId=world.client)
        self.body = p.createMultiBody(0, -1, vis, (start[0], start[1], 0.85),
                                      physicsClientId=world.client)

    @property
    def done(self) -> bool:
        return self.i >= len(self.script)

    def tick(self, robot_xy: tuple[float, float]) -> None:
        """Advance the script by one control tick."""
        self.salient = False
        if self.done:
            return
        s, t = self.script[self.i], self.world.t
        if s.action == "walk":
            if math.dist(robot_xy, self.xy) <= WAIT_FOR_ROBOT:
                d = math.dist(self.xy, s.at)
                step = WALK * TICK
                if d <= step:
                    self.xy = s.at
                    self.i += 1
                else:
                    self.xy = (self.xy[0] + (s.at[0] - self.xy[0]) * step / d,
                               self.xy[1] + (s.at[1] - self.xy[1]) * step / d)
                p.resetBasePositionAndOrientation(self.body, (self.xy[0], self.xy[1], 0.85),
                                                  (0, 0, 0, 1), physicsClientId=self.world.client)
                self.path.append(self.xy)
        elif s.action in ("wait", "cue"):
            if self.until is None:
                self.until = t + s.seconds
            self.salient = s.action == "cue"
            if t >= self.until - 1e-9:
                self.until = None
                self.i += 1
        elif s.action == "hand":
            robot, body = self.world.robot, self.world.objects[s.obj]
            ee = robot.end_effector()
            p.resetBasePositionAndOrientation(body, ee, (0, 0, 0, 1),
                                              physicsClientId=self.world.client)
            robot.grasp(body, s.obj)
            self.i += 1
        elif s.action == "take":
            robot, body = self.world.robot, self.world.objects[s.obj]
            robot.release()
            p.resetBasePositionAndOrientation(body, (s.at[0], s.at[1], 0.07), (0, 0, 0, 1),
                                              physicsClientId=self.world.client)
            self.i += 1
        else:
            raise ValueError(f"unknown teacher action {s.action!r}")


def delivery_script() -> tuple[tuple[float, float], list[Step]]:
    """Fig. 4(a): to the source, the box handed over, through the gate, to the destination,
    the box taken, back to the source; the marker raised at each of these moments."""
    return (2.85, 1.1), [
        Step("walk", (4.45, 1.1)), Step("wait", seconds=2.0), Step("cue", seconds=1.0),
        # beside the stand, take the box off it and put it between the grippers
        Step("walk", (3.95, 0.62)), Step("hand"), Step("wait", seconds=1.0),
        Step("cue", seconds=1.0),
        # step in front of the robot (hiding the source), then lead on to the gate
        Step("walk", (3.75, 1.12)), Step("wait", seconds=1.5),
        Step("walk", (3.5, 1.9)), Step("walk", (2.5, 2.1)), Step("walk", (2.7, 2.8)),
        Step("walk", (2.7, 4.55)),
        Step("wait", seconds=1.5), Step("cue", seconds=1.0),
        Step("walk", (2.7, 6.15)), Step("wait", seconds=2.0), Step("cue", seconds=1.0),
        Step("walk", (2.75, 5.45)), Step("wait", seconds=1.5),
        Step("take", (3.3, 5.7)), Step("cue", seconds=1.0), Step("wait", seconds=1.0),
        Step("walk", (3.6, 4.4)), Step("walk", (3.0, 3.3)), Step("walk", (3.2, 2.2)),
        Step("walk", (4.45, 1.1)), Step("wait", seconds=2.5), Step("cue", seconds=1.0),
        Step("wait", seconds=1.0),
    ]


def visiting_script() -> tuple[tuple[float, float], list[Step]]:
    """Fig. 6(a): through the light-orange/yellow gate, visit light green, come back through
    the pink/orange gate."""
    return (4.05, 1.95), [
        Step("walk", (4.05, 4.35)), Step("wait", seconds=1.5), Step("cue", seconds=1.0),
        Step("walk", (4.05, 6.2)), Step("wait", seconds=2.0), Step("cue", seconds=1.0),
        Step("walk", (4.05, 5.55)), Step("wait", seconds=1.5),  # in front of it: hidden
        Step("walk", (2.6, 6.2)), Step("walk", (1.2, 5.6)), Step("walk", (1.0, 3.1)),
        Step("wait", seconds=1.5), Step("cue", seconds=1.0), Step("walk", (1.0, 1.3)),
        Step("wait", seconds=1.0),
    ]



def jittered(script, seed: int, amount: float):
    """The same script with every walking goal moved by up to ``amount`` metres (seeded): a
    person never walks the same path twice."""
    import random
    rng = random.Random(seed)
    start, steps = script
    out = []
    for st in steps:
        if st.action == "walk" and amount > 0:
            st = Step(st.action, (st.at[0] + rng.uniform(-amount, amount),
                                  st.at[1] + rng.uniform(-amount, amount)), st.seconds, st.obj)
        out.append(st)
    return start, out


def human_teaches(scenario, script, label: str, props: bool = True, seed: int = 0,
                  max_time: float = 200.0, picture=None,
                  progress: Callable[[float], None] | None = None,
                  noise: tuple[float, float] = (0.0, 0.0)) -> Episode:
    """A human-led demonstration: the robot follows, watches, and learns a network labelled
    ``label``. ``script`` is ``(start, steps)`` (:func:`delivery_script`); ``noise`` is the
    learner's tracker noise (deg, m); ``progress(sim_time)`` is called every 5 sim seconds."""
    wall = time.perf_counter()
    start, steps = script
    with world_for(scenario, seed, props) as w:
        objects = ("box",) if props else ()
        learner = Learner(target_names(w.scenario), objects, seed, noise[0], noise[1])
        teacher = HumanTeacher(w, start, steps)
        posts = [t.at for t in w.scenario.targets]
        avoid = AvoidObstacles()
        robot_path = []
        while not teacher.done and w.t < max_time:
            sensors = w.sense()
            teacher.tick(sensors.pose[:2])
            learner.observe(sensors, teacher.salient, [(teacher.xy, TEACHER_RADIUS)])
            cmd = Command()
            v, wz = follow(sensors.pose, teacher.xy, trail=teacher.path, posts=posts)
            cmd.drive(v, wz, "follow")
            avoid(sensors, cmd)
            cmd.arm_joints = list(ARM_HOME)
            w.act(cmd)
            robot_path.append(sensors.pose[:2])
            w.step(TICK)
            if progress is not None and int(w.t * 10) % 50 == 0:
                progress(w.t)
        paths = {"learner": robot_path, "teacher": teacher.path}
        wall += draw(w, picture, paths)
        sim_time = w.t
        status = "success" if teacher.done else "timeout"
    trace = learner.trace()
    learned = learn_network(trace, label)
    return Episode(status, sim_time, time.perf_counter() - wall, trace, learned, paths)
