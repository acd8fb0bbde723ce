"""Demonstrations and experiments in the arena (seed 002 sections 3.1, 4.1 and 5).

The parts live in their own modules: following a leader in :mod:`sim.follow`, the learner's
trace recording in :mod:`sim.learner`, the scripted human teacher and its scripts in
:mod:`sim.human_teacher` (their names are re-exported here). This module runs the episodes and
the experiments:

* A *learner* robot follows its teacher and does nothing else with its base; its behaviors
  watch and every tick becomes one frame of a TRACE (:class:`~sim.learner.Learner`).
* A robot teacher is a robot running a learned network (:class:`~sim.network_executor.
  NetworkActivity`); it broadcasts a one-bit signal each time it achieves one of the network's
  behaviors, and the learner marks that frame salient. The marker and the bit carry the same
  information (section 3.1).
* :func:`human_teaches` runs a human-led demonstration (fig. 4, fig. 6);
  :func:`robot_teaches` one robot-to-robot transmission (:func:`learn_from_robot`, what
  ``POST /networks`` with a teacher runs); :func:`run_network`
  runs a network on its own; :func:`transfer_chain` repeats transmissions until one fails
  (the task transfer rate, TTR).

Choices (``docs/networks.md``): the learner follows at ``FOLLOW_DISTANCE`` (1.35 m, centre to
centre, which keeps our 1 m-long robot clear of its teacher), straight for its leader unless
that line passes a post; the teacher's body hides targets behind it from the learner's camera
and laser (that is how the destination stops being tracked when the teacher steps in to take
the box). A robot learner retraces its robot teacher's path (:class:`TrailFollower`), treats
the one-bit signal like a marker held ``SIGNAL_HOLD`` seconds, merges sightings up to
``ROBOT_EPSILON`` apart, and watches ``AFTER`` seconds more while the finished teacher drives
on. "The same task" compares the sequencing of behaviors (:func:`steps`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

from kb.structures import BehaviorNetwork
from reasoning.behavior_network import Learned, learn_network
from sim.activity import ActivitySelector, Command
from sim.arena import Base, furnish, sense_base
from sim.behaviors import AvoidObstacles
from sim.goal_behaviors import ARM_HOME, TEACHER_RADIUS
from sim.follow import FOLLOW_DISTANCE, TrailFollower, follow  # noqa: F401 (re-exported)
from sim.human_teacher import (WAIT_FOR_ROBOT, WALK, HumanTeacher, Step,  # noqa: F401
                               delivery_script, jittered, visiting_script)
from sim.learner import Learner  # noqa: F401 (re-exported)
from sim.network_executor import NetworkActivity
from sim.scenario import scenario_from
from sim.world import TICK, World

#: what of a teacher robot hides targets from its follower: its base is 0.39 m high and the
#: targets 0.6 m, so only the folded arm above the base (a column about 0.12 m in radius) does
ROBOT_RADIUS = 0.12


# --------------------------------------------------------------------------- episodes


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


def _targets(scenario) -> list[str]:
    return [t.name for t in scenario.targets]


def _world(scenario_dict, props: bool, seed: int) -> World:
    """A world from a SCENARIO dict, a built-in world's name or a validated Scenario."""
    from sim.scenario import Scenario
    sc = scenario_dict if isinstance(scenario_dict, Scenario) else scenario_from(scenario_dict)
    w = World(sc, seed=seed)
    if props:
        furnish(w)
    return w


def _picture(world: World, picture, paths: dict) -> float:
    """Draw the top view when asked for; the seconds drawing took (not the run's)."""
    if picture is None:
        return 0.0
    import time

    from sim.arena import top_view_png
    t0 = time.perf_counter()
    top_view_png(world, picture, paths)
    return time.perf_counter() - t0


def human_teaches(scenario_dict: dict, script, label: str, props: bool = True,
                  seed: int = 0, max_time: float = 200.0, picture=None,
                  progress: Callable[[float], None] | None = None,
                  noise: tuple[float, float] = (0.0, 0.0)) -> Episode:
    """A human-led demonstration: the robot follows, watches, and learns a network.
    ``noise`` is the learner's tracker noise (deg, m)."""
    import time as _time
    wall = _time.perf_counter()
    start, steps = script
    with _world(scenario_dict, props, seed) as w:
        scenario = w.scenario
        objects = ("box",) if props else ()
        learner = Learner(_targets(scenario), objects, seed, noise[0], noise[1])
        teacher = HumanTeacher(w, start, steps)
        posts = [t.at for t in scenario.targets]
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
        wall += _picture(w, picture, paths)
        sim_time = w.t
        status = "success" if teacher.done else "timeout"
    trace = learner.trace()
    learned = learn_network(trace, label)
    return Episode(status, sim_time, _time.perf_counter() - wall, trace, learned, paths)


def run_network(network: BehaviorNetwork, scenario_dict: dict, props: bool = True,
                seed: int = 0, max_time: float = 200.0, noise: tuple[float, float] = (0, 0),
                picture=None, world_hook: Callable[[World], None] | None = None) -> Episode:
    """The robot runs ``network`` on its own (with reactive obstacle avoidance), as POST /run
    does; ``world_hook(world)`` is called every tick (to change the world mid-run)."""
    import time as _time
    wall = _time.perf_counter()
    with _world(scenario_dict, props, seed) as w:
        act = NetworkActivity(network, {"seed": seed, "angle_noise": noise[0],
                                        "distance_noise": noise[1],
                                        "targets": _targets(w.scenario)})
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
        wall += _picture(w, picture, {"robot": path})
        sim_time = w.t
        objects = dict(w.sense().objects)
    return Episode(status, sim_time, _time.perf_counter() - wall, paths={"robot": path},
                   transcript=transcript, signals=list(act.signals), objects=objects)


ROBOT_EPSILON = 5.0  # s: a robot teacher hides targets from its follower for seconds
AFTER = 6.0  # s the learner keeps watching after its teacher is done (the teacher drives on)
SIGNAL_HOLD = 4.0  # s a robot's one-bit "pay attention" message stays in force, like a marker


def robot_teaches(network: BehaviorNetwork, scenario_dict, label: str, seed: int = 0,
                  noise: tuple[float, float] = (0.0, 0.0), max_time: float = 200.0,
                  picture=None, epsilon: float = ROBOT_EPSILON) -> Episode:
    """One robot-to-robot transmission: the teacher runs ``network`` (and signals each achieved
    behavior); the learner, an arm-less base starting behind it, follows and learns."""
    import time as _time
    wall = _time.perf_counter()
    with _world(scenario_dict, False, seed) as w:
        targets = _targets(w.scenario)
        act = NetworkActivity(network, {"seed": seed, "angle_noise": noise[0],
                                        "distance_noise": noise[1], "targets": targets})
        x, y, yaw = w.robot.pose()
        learner_base = Base(w, (x - FOLLOW_DISTANCE * math.cos(yaw),
                                y - FOLLOW_DISTANCE * math.sin(yaw)), yaw)
        learner = Learner(targets, (), seed + 1000, noise[0], noise[1])
        follower = TrailFollower()
        selector = ActivitySelector()
        selector.start(act, 0)
        selector.start(AvoidObstacles(), 10)
        status, transcript, tpath, lpath = "timeout", [], [], []
        finished_at = heard = None
        while w.t < max_time:
            sensors = w.sense()
            if finished_at is None:
                cmd = selector.tick(sensors)
            else:  # done: the teacher goes on its way, out of the learner's view
                cmd = Command()
                cmd.drive(0.35, 0.0, "leave")
                AvoidObstacles()(sensors, cmd)
            transcript += [{"t": round(sensors.t, 1), **e} for e in cmd.events]
            if any(e["event"] == "signal" for e in cmd.events):
                heard = sensors.t
            signal = heard is not None and sensors.t - heard < SIGNAL_HOLD - 1e-9
            w.act(cmd)
            lsens = sense_base(w, learner_base)
            learner.observe(lsens, signal, [(sensors.pose[:2], ROBOT_RADIUS)])
            lpath.append(lsens.pose[:2])
            if not tpath or math.dist(tpath[-1], sensors.pose[:2]) > 0.05:
                tpath.append(sensors.pose[:2])
            v, wz = follower(lsens.pose, sensors.pose[:2], tpath)
            learner_base.drive(v, wz)
            done = [s for a, s in selector.finished if a is act]
            if done and finished_at is None:
                status, finished_at = done[0].word, w.t
            if finished_at is not None and w.t - finished_at >= AFTER - 1e-9:
                break
            w.step(TICK)
        paths = {"teacher": tpath, "learner": lpath}
        wall += _picture(w, picture, paths)
        sim_time = w.t
    trace = learner.trace()
    learned = learn_network(trace, label, epsilon=epsilon)
    return Episode(status, sim_time, _time.perf_counter() - wall, trace, learned, paths,
                   transcript, list(act.signals))


def learn_from_robot(network: BehaviorNetwork, world="arena", label: str | None = None,
                     seed: int = 0, max_time: float = 200.0) -> tuple[Episode, bool]:
    """Robot-to-robot teaching as ``POST /networks`` with a ``teacher`` asks for it (seed 002
    section 5): in ``world`` (a built-in world's name or a SCENARIO, default the ``arena``) a
    teacher robot runs ``network`` and signals each behavior it achieves; a learner follows,
    records its trace and learns a network labelled ``label``. Returns the episode and whether
    the learner's network *reproduces* the teacher's (the same steps in the same order,
    :func:`same_task`, and the teacher completed its run). The learner has no gripper (seed
    002's pair had one), so PickUp and Drop are not observed by it: a delivery network is not
    passed on whole, as in the paper, which taught robots only the visiting task."""
    ep = robot_teaches(network, world, label or network.label, seed=seed, max_time=max_time)
    reproduces = ep.status == "success" and same_task(ep.network, network)
    return ep, reproduces


# --------------------------------------------------------------------------- task transfer rate


def sequence(network: BehaviorNetwork) -> list[str]:
    """The behaviors of a network in the order they were demonstrated (Init left out)."""
    return [n.behavior for n in network.nodes if n.behavior != "Init"]


TOGETHER = 4.0  # s: behaviors first observed this close together form one step of the task


def steps(network: BehaviorNetwork, together: float = TOGETHER) -> list[list[str]]:
    """The task's sequencing: behaviors in the order they were first observed, those first
    observed within ``together`` seconds of each other (a gate's two posts) as one step."""
    nodes = sorted((n for n in network.nodes if n.behavior != "Init"),
                   key=lambda n: n.interval[0])
    out: list[list[str]] = []
    last = None
    for n in nodes:
        if last is not None and n.interval[0] - last <= together:
            out[-1].append(n.behavior)
        else:
            out.append([n.behavior])
        last = n.interval[0]
    return [sorted(g) for g in out]


def same_task(learned: BehaviorNetwork, reference: BehaviorNetwork) -> bool:
    """Structurally the same task -- "sequencing of the relevant behaviors", how section 4.1
    inspects a learned representation: the same steps in the same order (see :func:`steps`)."""
    return steps(learned) == steps(reference)


@dataclass
class Chain:
    """One trial of repeated robot-to-robot teaching: TTR is the number of the transmission
    that failed (a TTR of k: the task was passed on k - 1 times)."""

    ttr: int
    episodes: list[Episode]
    reason: str


def transfer_chain(reference: BehaviorNetwork, scenario_dict: dict, seed: int,
                   noise: tuple[float, float], max_links: int = 12,
                   on_episode: Callable[[int, Episode], None] | None = None) -> Chain:
    """Teach robot to robot, each learner becoming the next teacher, until a transmission
    fails: the teacher does not complete the task, or the learner's network is not the task."""
    current = reference
    episodes = []
    for k in range(1, max_links + 1):
        ep = robot_teaches(current, scenario_dict, reference.label, seed=seed * 100 + k,
                           noise=noise)
        episodes.append(ep)
        if on_episode is not None:
            on_episode(k, ep)
        if ep.status != "success":
            return Chain(k, episodes, f"teacher {ep.status}")
        if not same_task(ep.network, reference):
            return Chain(k, episodes, "learned " + " > ".join(sequence(ep.network)))
        current = ep.network
    return Chain(max_links + 1, episodes, "no failure")


def _root(f, lo: float = 0.0, hi: float = 1.0) -> float:
    """Where the increasing ``f`` crosses 0 on [lo, hi], by 100 bisections."""
    for _ in range(100):
        mid = (lo + hi) / 2
        if f(mid) > 0:
            hi = mid
        else:
            lo = mid
    return (lo + hi) / 2


def binomial_ci(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Exact (Clopper-Pearson) confidence limits for a success rate. For 9 of 10 at 95% this
    gives [0.5550, 0.9975]; seed 002's Paulson-Camp-Pratt approximation gave [0.5552, 0.9975]."""
    a = (1 - confidence) / 2

    def tail_ge(k: int, q: float) -> float:  # P(Bin(n, q) >= k)
        return sum(math.comb(n, i) * q ** i * (1 - q) ** (n - i) for i in range(k, n + 1))

    low = 0.0 if successes == 0 else _root(lambda q: tail_ge(successes, q) - a)
    # upper limit: P(Bin(n, q) <= successes) = a
    high = 1.0 if successes == n else _root(lambda q: a - (1 - tail_ge(successes + 1, q)))
    return low, high


def geometric_ci(ttrs: list[int], confidence: float = 0.98) -> tuple[float, float, float]:
    """Mean TTR and an exact confidence interval for the mean 1/p of a geometric distribution
    (support 1, 2, ...), from the sum of the observations (negative binomial; Clemans 1959).

    With n trials summing to s: P(S <= s | p) = P(Binomial(s, p) >= n), so the limits on p
    solve P(Binomial(s, p) >= n) = a/2 and P(Binomial(s - 1, p) <= n - 1) = a/2.
    """
    n, s = len(ttrs), sum(ttrs)
    a = (1 - confidence) / 2

    def binom_cdf(k: int, m: int, q: float) -> float:
        return sum(math.comb(m, i) * q ** i * (1 - q) ** (m - i) for i in range(0, k + 1))

    def solve(f):
        return _root(f, 1e-9, 1 - 1e-9)

    # large p makes S small. Upper limit: P(S >= s | p_up) = a; lower: P(S <= s | p_lo) = a
    p_up = 1.0 if s == n else solve(lambda q: a - binom_cdf(n - 1, s - 1, q))
    p_lo = solve(lambda q: (1 - binom_cdf(n - 1, s, q)) - a)
    mean = s / n
    return mean, 1.0 / p_up, 1.0 / p_lo
