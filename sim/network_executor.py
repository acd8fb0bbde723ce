"""Running a stored behavior network on the robot (seed 002 section 2), kind ``network``.

:class:`NetworkActivity` is an :class:`~sim.activity.Activity`: every tick it turns the sensors
into an observation (:class:`sim.goal_behaviors.Perceiver`), asks every node's goal behavior
whether its effects hold, lets :class:`reasoning.activation.NetworkRun` spread activation and
apply the activation rule, and runs the active behaviors' actions. It succeeds when Init sees
every behavior achieved.

Choices (``docs/networks.md``):

* Several behaviors may be active at once (PickUp holds the box while Track drives). Each
  behavior uses a resource, the base or the arm; the first active node in network order gets
  it. With no arm behavior active the arm folds home; with no base behavior the base stops.
* Track nodes seen together in the demonstration (their intervals overlap: a gate's two
  posts, :func:`reasoning.network_structure.seen_together`, the reading that also makes them
  one step of the task) that have not been achieved a minute after they first acted steer
  together to the one pose that meets both goals
  (:meth:`sim.goal_behaviors.Track.joint_pose`), entering it straight along its heading.
* Failure, as the paper's one failed run ("a time-out in tracking the green target"): a node
  that stays active ``NODE_TIMEOUT`` sim seconds without achieving its goal, or
  ``IDLE_TIMEOUT`` seconds with no node active, ends the run with FAILURE.
* A robot running a network is a teacher for another robot (section 3.1): every time a node
  is achieved it broadcasts a one-bit signal, recorded in :attr:`NetworkActivity.signals` and
  as a ``signal`` transcript event.

Transcript events: ``task_start``/``task_end`` (kind ``network``), and per node the behavior's
lower-case name (``track`` with ``target``, ``angle``, ``distance``; ``pickup``; ``drop``) when
it becomes active and ``<name>_end`` with ``status`` (``success`` once achieved, else
``halted``) when it stops.
"""

from __future__ import annotations

from kb.structures import BehaviorNetwork
from reasoning.activation import INIT, NetworkRun
from reasoning.network_structure import seen_together
from sim.activity import Activity, Command, Sensors
from sim.executors import register, register_behavior
from sim.goal_behaviors import ARM_HOME, GoalBehavior, Perceiver, Track, make
from sim.status import Status

NODE_TIMEOUT = 90.0
IDLE_TIMEOUT = 30.0


class NetworkActivity(Activity):
    """Execute ``network`` by activation spreading; ``params`` may give ``seed``,
    ``angle_noise`` (deg) and ``distance_noise`` (m) for the robot's target tracker, and
    ``targets`` (more target names to perceive, e.g. distractors that occlude)."""

    name = "network"
    resource = "base"

    def __init__(self, network: BehaviorNetwork, params: dict | None = None) -> None:
        super().__init__(network.label)
        self.network = network
        self.params = dict(params or {})
        self.behaviors: dict[str, GoalBehavior] = {
            n.id: make(n.behavior, n.params) for n in network.nodes if n.behavior != INIT}
        self.targets = {b.target for b in self.behaviors.values() if isinstance(b, Track)}
        # Tracks seen together in the demonstration (a gate's two posts) steer to one joint
        # pose
        nodes = {n.id: n for n in network.nodes}
        for i, b in self.behaviors.items():
            if isinstance(b, Track):
                b.companions = [o for j, o in self.behaviors.items()
                                if j != i and isinstance(o, Track)
                                and seen_together(nodes[i], nodes[j])]
        self.targets |= set(self.params.get("targets", []))
        self.signals: list[tuple[float, str]] = []
        self.run_state: NetworkRun | None = None

    def initialise(self) -> None:
        self.run_state = NetworkRun(self.network)
        p = self.params
        self.perceiver = Perceiver(self.targets, int(p.get("seed", 0)),
                                   float(p.get("angle_noise", 0.0)),
                                   float(p.get("distance_noise", 0.0)))
        self.active: list[str] = []
        self.since: dict[str, float] = {}
        self.idle_since: float | None = None
        self.started = False
        self.signals = []
        self.history: list[tuple[float, list[str]]] = []

    def update(self, sensors: Sensors, command: Command) -> Status:
        t = sensors.t
        if not self.started:
            command.emit("task_start", label=self.label, kind="network")
            self.started = True
        obs = self.perceiver.observe(sensors)
        met = {i: b.effects(obs) for i, b in self.behaviors.items()}
        step = self.run_state.step(met)
        for n in step.achieved:
            self.signals.append((t, n))
            command.emit("signal", node=n)
        now = step.active
        for n in self.active:
            if n not in now:
                b = self.behaviors[n]
                status = "success" if n in self.run_state.achieved else "halted"
                command.emit(f"{b.event}_end", node=n, status=status)
                self.since.pop(n, None)
        for n in now:
            if n not in self.active:
                b = self.behaviors[n]
                b.start(obs)
                self.since[n] = t
                fields = {"node": n, "target": b.target}
                if isinstance(b, Track):
                    fields.update(angle=b.angle, distance=b.distance)
                command.emit(b.event, **fields)
        self.active = list(now)
        self.history.append((t, list(now)))
        if step.complete:
            command.drive(0.0, 0.0, self.label)
            command.emit("task_end", label=self.label, status="success")
            return Status.SUCCESS
        self._act(obs, command, now)
        if now:
            self.idle_since = None
        elif self.idle_since is None:
            self.idle_since = t
        late = [n for n, t0 in self.since.items() if t - t0 > NODE_TIMEOUT]
        if late or (self.idle_since is not None and t - self.idle_since > IDLE_TIMEOUT):
            reason = f"time-out in {late[0]}" if late else "no behavior could be activated"
            command.drive(0.0, 0.0, self.label)
            command.emit("task_end", label=self.label, status="fail", reason=reason)
            return Status.FAILURE
        return Status.RUNNING

    def _act(self, obs, command: Command, active: list[str]) -> None:
        base = next((n for n in active if self.behaviors[n].resource == "base"), None)
        arm = next((n for n in active if self.behaviors[n].resource == "arm"), None)
        if base is not None:
            self.behaviors[base].act(obs, command)
        if arm is not None:
            self.behaviors[arm].act(obs, command)  # may move a free base to get in reach
        if command.base_owner is None:
            command.drive(0.0, 0.0, self.label)
        if command.arm_target is None and command.arm_joints is None:
            command.arm_joints = list(ARM_HOME)

    def terminate(self, new_status: Status) -> None:
        self.active = []


class BehaviorActivity(Activity):
    """One goal behavior as a primitive a dialog task or todolist can call ("track", "pick up",
    "drop", "push", "open the door"): ``params`` give ``target`` (``object``/``door`` also
    accepted) and, for Track, ``angle`` and ``distance``. SUCCESS when its effects hold, FAILURE
    after ``NODE_TIMEOUT`` sim seconds."""

    resource = "base"

    def __init__(self, btype: str, label: str, params: dict | None = None) -> None:
        super().__init__(label)
        params = dict(params or {})
        target = params.pop("target", None) or params.pop("object", None) or \
            params.pop("door", None)
        self.behavior_id = f"{btype}({target})" if target else btype
        self.goal_params = {k: v for k, v in params.items() if k in ("angle", "distance")}
        if btype == "Track" and not self.goal_params:
            self.goal_params = {"angle": 90.0, "distance": 1.2}
        self.name = btype.lower()

    def initialise(self) -> None:
        self.behavior = make(self.behavior_id, self.goal_params)
        targets = [self.behavior.target] if isinstance(self.behavior, Track) else []
        self.perceiver = Perceiver(targets)
        self.started: float | None = None

    def update(self, sensors: Sensors, command: Command) -> Status:
        obs = self.perceiver.observe(sensors)
        if self.started is None:
            self.started = sensors.t
            self.behavior.start(obs)
            command.emit(self.name, node=self.behavior_id, target=self.behavior.target)
        if self.behavior.effects(obs):
            command.drive(0.0, 0.0, self.label)
            command.emit(f"{self.name}_end", node=self.behavior_id, status="success")
            return Status.SUCCESS
        if sensors.t - self.started > NODE_TIMEOUT:
            command.emit(f"{self.name}_end", node=self.behavior_id, status="fail")
            return Status.FAILURE
        self.behavior.act(obs, command)
        return Status.RUNNING


def _factory(structure: BehaviorNetwork, params: dict, resolve) -> NetworkActivity:
    return NetworkActivity(structure, params)


register("network", _factory)
for _type in ("Track", "PickUp", "Drop", "Push", "OpenDoor"):
    register_behavior(_type, lambda label, params, _t=_type: BehaviorActivity(_t, label, params))
