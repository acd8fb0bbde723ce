"""Demo scenario: setting the table learned from one demonstration (seed 001, section V).

A person sets the table once in the simulated kitchen (bowl, then glass, from the sink to the
table) while the robot watches; the learned task map is stored; then the robot sets the table
from the paper's two start states (all on the sink; the bowl already on the table) and from one
with a plate in the bowl's place, with the paper's faults switched on in the last run. Each
run prints its execution map and outcome; a picture of each final table is saved.
"""

from __future__ import annotations

from pathlib import Path

TITLE = "Setting the table from one demonstration (seed 001)"

BOWL_T, GLASS_T = (-0.0432, 0.0075), (-0.2226, 0.0148)
SINK = [0.0, 2.5, 1.570796]
TABLE = [2.5, 0.0, 0.0]


def _obj(i, t, x, y):
    return {"id": i, "type": t, "pos": [x, y, 0.0]}


STARTS = [
    ("all on the sink (first perform test)", None, {"world": "kitchen", "zones": {
        "table": {"pose": TABLE, "objects": []},
        "sink": {"pose": SINK, "objects": [_obj("bowl", "bowl", 0.05, -0.15),
                                           _obj("glass", "glass", -0.12, 0.12)]}}}),
    ("the bowl already on the table at its place (second perform test)", None, {
        "world": "kitchen", "zones": {
            "table": {"pose": TABLE, "objects": [_obj("bowl", "bowl", *BOWL_T)]},
            "sink": {"pose": SINK, "objects": [_obj("glass", "glass", -0.05, 0.1)]}}}),
    ("a plate in the bowl's place; bowl and glass crowded on the sink; grasps may fail", {
        "crowded_grasp": 1.0, "drop": 0.5}, {"world": "kitchen", "zones": {
            "table": {"pose": TABLE, "objects": [_obj("plate", "plate", -0.03, 0.03)]},
            "sink": {"pose": SINK, "objects": [_obj("bowl", "bowl", -0.1326, 0.0051),
                                               _obj("glass", "glass", -0.0512, 0.0123)]}}}),
    ("all on the sink, rough drives shake objects out of the gripper", {"slip": 0.3},
     "kitchen"),
]


def _steps(steps) -> str:
    return ", ".join(f"{s['primitive'].capitalize()}({s['object']}@{s['zone']})" for s in steps)


def _with_furniture(result):
    """The run with the zones' outlines drawn as obstacles, for the top-down picture."""
    from dataclasses import replace

    from sim.manipulation import geometry_from
    sc = result.scenario
    outlines = [seg for i, (zone, state) in enumerate(sc.zones.items())
                for seg in geometry_from(zone, state, i).outline()]
    return replace(result, scenario=replace(sc, obstacles=list(sc.obstacles) + outlines))


def run(kb, say, output: Path) -> None:
    from reasoning.execution_map import plan
    from sim.manipulation import watch_demonstration
    from sim.pictures.path import path_picture
    from sim.pictures.scene import zone_picture
    from sim.pictures.task_map import plan_picture
    from sim.runner import run as run_activity
    from sim.scenario import scenario_from
    from sim.world import World

    say("### Learning (section V-A): one demonstration, segmented by vocal commands")
    with World(scenario_from("kitchen")) as world:
        task_map, session = watch_demonstration(world, "set the table", [
            [("bowl", "table", BOWL_T)], [("glass", "table", GLASS_T)]])
    for line in session.log:
        say(f"    {line}")
    kb.save(task_map)
    say(f"Task map 'set the table' ({len(task_map.steps)} steps): "
        f"{_steps([s.to_dict() for s in task_map.steps])}")
    for zone, state in task_map.final.items():
        objs = ", ".join(f"{o.type} {o.id} at ({o.pos[0]:+.3f}, {o.pos[1]:+.3f})"
                         for o in state.objects) or "empty"
        say(f"- final state of the {zone}: {objs}")
    say("")
    for n, (title, faults, world) in enumerate(STARTS, 1):
        say(f"### Performing {n}: {title}")
        scenario = scenario_from(world)
        if faults:
            scenario.faults = faults
        em = plan(task_map, scenario.zones)
        say(f"Execution map: {_steps([s.to_dict() for s in em.steps])}")
        for step, why in em.pruned:
            say(f"- pruned {step.primitive.capitalize()}({step.object}@{step.zone}): {why}")
        for step, why in em.added:
            say(f"- added {step.primitive.capitalize()}({step.object}@{step.zone}): {why}")
        strip = output / f"set_the_table_{n}_plan.png"
        plan_picture(task_map, em, strip,
                     f"set the table, start {n}: task map and execution map")
        say(f"![task map and execution map {n}]({strip.name})")
        result = run_activity(kb, "set the table", world=scenario, max_time=400, seed=n - 1)
        for ev in result.transcript:
            if ev["event"] in ("pick_end", "place_end"):
                say(f"    t={ev['t']:6.1f}  {ev['event'][:-4]:5s} {ev['object']:6s} "
                    f"{ev['zone']:6s} {ev['status']}")
            elif ev["event"] in ("retry", "replan", "fault"):
                detail = {k: v for k, v in ev.items() if k not in ("t", "event", "steps")}
                say(f"    t={ev['t']:6.1f}  {ev['event'].upper()} {detail}")
        speed = result.sim_time / result.wall_time if result.wall_time else 0.0
        end = [e for e in result.transcript if e["event"] == "task_end"]
        reason = f" ({end[0]['reason']})" if end and end[0].get("reason") else ""
        say(f"Outcome: {result.status}{reason} after {result.sim_time:.1f} sim s "
            f"({speed:.0f}x real time).")
        if end and "final" in end[0]:
            picture = output / f"set_the_table_{n}.png"
            final = scenario_from({"world": "kitchen", "zones": end[0]["final"],
                                   "robot": {"at": "table"}})
            with World(final) as w:
                zone_picture(w, picture, "table", title=f"the table after run {n}")
            say(f"![the table after run {n}]({picture.name})")
        route = path_picture(_with_furniture(result), output / f"set_the_table_{n}_path.png",
                             f"set the table, run {n}")
        say(f"![the robot's path in run {n}]({route.name})")
        say("")

    say("### Clearing the table (section V's second benchmark)")
    set_table = {"world": "kitchen", "zones": {
        "table": {"pose": TABLE, "objects": [_obj("bowl", "bowl", *BOWL_T),
                                             _obj("glass", "glass", *GLASS_T)]},
        "sink": {"pose": SINK, "objects": []}}}
    with World(scenario_from(set_table)) as world:
        clear_map, _ = watch_demonstration(world, "clear the table", [
            [("bowl", "sink", (-0.13, -0.05))], [("glass", "sink", (-0.05, 0.12))]])
    kb.save(clear_map)
    say(f"Task map 'clear the table': {_steps([s.to_dict() for s in clear_map.steps])}")
    half = {"world": "kitchen", "zones": {
        "table": {"pose": TABLE, "objects": [_obj("bowl", "bowl", 0.0, 0.15)]},
        "sink": {"pose": SINK, "objects": [_obj("glass", "glass", -0.05, 0.12)]}}}
    half_map = plan(clear_map, scenario_from(half).zones).to_dict()["steps"]
    say(f"Execution map from a half-cleared table: {_steps(half_map)}")
    result = run_activity(kb, "clear the table", world=set_table, max_time=400)
    say(f"Run from the set table: {result.status} after {result.sim_time:.1f} sim s, "
        f"{len(result.events('pick'))} picks and {len(result.events('place'))} places.")
    say("")
