"""Simulation benchmark: physics alone, and every scenario's run against it (issues 3 and 14).

Measures, headless (pybullet DIRECT, 240 Hz physics, 10 Hz control):

* raw physics: steps per second for the Husky + Kuka with a table and 5 objects (DESIGN.md's
  reference figure: ~5,000 steps/s on this kind of machine);
* the cost of one control tick's perception (``World.sense``) and of a TinyRenderer camera
  image, to show why perception reads the simulation state;
* for every scenario (the lab's patrol and tour, the kitchen's table setting plain and with
  faults, the arena's delivery and visiting networks), run through ``sim.runner.run`` exactly
  as ``POST /run`` does: the run's physics steps per second against what pybullet alone
  achieves stepping the same scene. Issue 14's target: the run keeps at least 80% of it, so
  control, perception and planning cost little on top of physics. "The same scene" two ways:

  - *the run's own states* (:class:`SameStates`, in the same run): every 2 sim seconds the
    simulation state is saved, pybullet alone steps it 0.5 s with no control (the motors keep
    their last targets), and the state is restored, so the run goes on as it would have (a
    seeded run ends the same, to the last digit of its path); that time is left out of the
    run's;
  - *the start scene, standing*: the scenario's world built as the run builds it, stepped just
    before and just after the run (their mean). A standing robot far from the furniture is a
    lighter scene than a driving, reaching one, so this ratio is lower for reasons that are
    not control.

  Each is measured in CPU seconds of the thread that runs pybullet (``time.thread_time``) and
  in wall seconds (the target's own terms): on a shared machine the wall clock also counts the
  other processes' turns, which differ from one measurement to the next, while the CPU time is
  the work done.

Run: ``python benchmarks/bench_sim.py`` (every scenario; ``--quick``: the patrol, the table
setting with faults and the fig. 5 delivery; ``--only NAME``, repeatable; ``--repeat N``: the
best of N runs). ``--against DIR`` measures each scenario twice, side by side, in alternating
child processes: once with the code checked out in ``DIR`` (the "before", e.g. a ``git
worktree`` of an earlier commit) and once with this checkout's. Results:
``benchmarks/results/sim.json``.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

#: name -> (label, world, seed): the scenarios of the per-scenario comparison
QUICK = ("patrol", "table-faults", "delivery")


def scenarios() -> dict[str, tuple[str, object, int]]:
    """Every scenario, as the demo runs it (``service/scenarios/``)."""
    lab = importlib.import_module("service.scenarios.10_lab")
    table = importlib.import_module("service.scenarios.20_set_the_table")
    out = {
        "patrol": ("patrol the lab", {"world": "lab", "robot": {"at": "lab center"},
                                      "people": lab.PATROL_PEOPLE}, 0),
        "tour": ("give the lab tour", {"world": "lab", "robot": {"at": "door"},
                                       "people": lab.TOUR_PEOPLE}, 0),
    }
    for name, n in (("table", 0), ("table-faults", 2), ("table-slips", 3)):
        _title, faults, world = table.STARTS[n]
        world = {"world": world} if isinstance(world, str) else dict(world)
        if faults:
            world["faults"] = faults
        out[name] = ("set the table", world, n)
    out["delivery"] = ("deliver the box", "arena", 0)
    out["visiting"] = ("visit the targets", "visiting", 0)
    return out


DESCRIPTION = {
    "patrol": "lab: patrol the lab (fig. 9 schedule)",
    "tour": "lab: give the lab tour (fig. 15 schedule)",
    "table": "kitchen: set the table (first perform test)",
    "table-faults": "kitchen with faults: crowded grasps (1.0) and drops (0.5)",
    "table-slips": "kitchen with faults: slips (0.3)",
    "delivery": "arena: deliver the box (fig. 5 network)",
    "visiting": "visiting: visit the targets (human-taught network)",
}


def physics_steps_per_second(steps: int = 4800) -> float:
    import pybullet as p

    from sim.scenario import scenario_from
    from sim.world import World
    sc = scenario_from({"locations": {"o": [0, 0]}, "robot": {"at": "o"}})
    with World(sc) as w:
        w.add_object("table", (1.2, 0, 0.35), size=(0.4, 0.6, 0.35), mass=0.0)
        for i in range(5):
            w.add_object(f"obj{i}", (1.0 + 0.1 * i, -0.2 + 0.1 * i, 0.75), mass=0.1)
        t = time.perf_counter()
        for _ in range(steps):
            p.stepSimulation(physicsClientId=w.client)
        return steps / (time.perf_counter() - t)


def perception_costs(n: int = 200) -> tuple[float, float]:
    from sim.pictures.scene import scene_image
    from sim.scenario import scenario_from
    from sim.world import World
    lab = importlib.import_module("service.scenarios.10_lab")
    with World(scenario_from({"world": "lab", "people": lab.PATROL_PEOPLE})) as w:
        t = time.perf_counter()
        for _ in range(n):
            w.sense()
        sense = (time.perf_counter() - t) / n
        t = time.perf_counter()
        scene_image(w)
        camera = time.perf_counter() - t
    return sense, camera


def scene_alone(world, seed: int, steps: int) -> tuple[float, float]:
    """Physics steps per wall second and per CPU second of pybullet alone stepping
    ``world``'s scene."""
    import pybullet as p

    from sim.scenario import scenario_from
    from sim.world import World
    with World(scenario_from(world), seed=seed) as w:
        t, cpu = time.perf_counter(), time.thread_time()
        for _ in range(steps):
            p.stepSimulation(physicsClientId=w.client)
        return steps / (time.perf_counter() - t), steps / (time.thread_time() - cpu)


class SameStates:
    """A ``world_hook`` for :func:`sim.runner.run`: pybullet alone stepping the run's own
    states. Every ``every`` physics steps it saves the state, steps ``steps`` times, timing
    that (wall and CPU), and restores the state; ``cost_wall`` and ``cost_cpu`` are all it
    took, to leave out of the run's time."""

    def __init__(self, every: int = 480, steps: int = 120) -> None:
        self.every, self.steps, self.next = every, steps, every
        self.n = 0
        self.wall = self.cpu = self.cost_wall = self.cost_cpu = 0.0

    def __call__(self, world) -> None:
        if world.steps < self.next:
            return
        import pybullet as p
        self.next += self.every
        c = world.client
        t0, c0 = time.perf_counter(), time.thread_time()
        state = p.saveState(physicsClientId=c)
        t1, c1 = time.perf_counter(), time.thread_time()
        for _ in range(self.steps):
            p.stepSimulation(physicsClientId=c)
        t2, c2 = time.perf_counter(), time.thread_time()
        p.restoreState(state, physicsClientId=c)
        p.removeState(state, physicsClientId=c)
        self.n += self.steps
        self.wall += t2 - t1
        self.cpu += c2 - c1
        self.cost_wall += time.perf_counter() - t0
        self.cost_cpu += time.thread_time() - c0


def kb_with_tasks():
    """A fresh in-memory KB with every scenario's activity (the visiting network is taught
    once, by the simulated human, as the demo does)."""
    from kb import KnowledgeBase, examples
    from sim.worlds.lab import lab_tasks
    kb = KnowledgeBase.open(None)
    for s in lab_tasks():
        kb.save(s)
    kb.save(examples.set_the_table())
    kb.save(examples.deliver_the_box())
    return kb


def visiting_network(kb) -> None:
    from sim import teacher as T
    from sim.worlds import arena
    human = T.human_teaches(dict(arena.VISITING, robot=arena.VISITING_LEARNER),
                            T.visiting_script(), "visit the targets", props=False)
    kb.save(human.network)


def measure(names, repeat: int = 1, alone_steps: int = 2400) -> list[dict]:
    """Each scenario's run and pybullet alone on its scene (before and after the run)."""
    from sim import runner
    from sim.executors import Resolver
    table = scenarios()
    rows = []
    with kb_with_tasks() as kb:
        Resolver(kb)  # imports every executor once, before anything is timed
        if "visiting" in names:
            visiting_network(kb)
        for name in names:
            label, world, seed = table[name]
            before = scene_alone(world, seed, alone_steps)
            best = None
            for _ in range(repeat):
                same = SameStates()
                cpu = time.thread_time()
                r = runner.run(kb, label, world, max_time=400, seed=seed, world_hook=same)
                cpu = time.thread_time() - cpu - same.cost_cpu
                if best is None or cpu < best[1]:
                    best = r, cpu, r.wall_time - same.cost_wall, same
            r, cpu, wall, same = best
            after = scene_alone(world, seed, alone_steps)
            steps = round(r.sim_time * 240)
            alone = (before[0] + after[0]) / 2
            alone_cpu = (before[1] + after[1]) / 2
            physics_cpu = getattr(r, "physics_cpu", 0.0) or None  # an earlier checkout: none
            rows.append({"name": name, "status": r.status, "sim_s": r.sim_time,
                         "wall_s": wall, "cpu_s": cpu, "end": list(r.path[-1]),
                         "same_steps_per_cpu_s": same.n / same.cpu,
                         "same_steps_per_s": same.n / same.wall,
                         "same_cpu_ratio": steps / cpu / (same.n / same.cpu),
                         "same_ratio": steps / wall / (same.n / same.wall),
                         "run_steps_per_s": steps / wall, "alone_steps_per_s": alone,
                         "alone_before": before[0], "alone_after": after[0],
                         "ratio": steps / wall / alone,
                         "run_steps_per_cpu_s": steps / cpu, "alone_steps_per_cpu_s": alone_cpu,
                         "alone_cpu_before": before[1], "alone_cpu_after": after[1],
                         "cpu_ratio": steps / cpu / alone_cpu,
                         "physics_share": physics_cpu / cpu if physics_cpu else None,
                         "load": os.getloadavg()[0]})
    return rows


def row_text(r: dict, tag: str = "") -> str:
    share = f"{r['physics_share']:.0%}" if r.get("physics_share") else "-"
    return (f"| {DESCRIPTION[r['name']]}{tag} | {r['status']} | {r['sim_s']:.1f} s | "
            f"{r['sim_s'] / r['wall_s']:.1f}x | {r['run_steps_per_cpu_s']:,.0f} / "
            f"{r['same_steps_per_cpu_s']:,.0f} = **{r['same_cpu_ratio']:.0%}** | "
            f"{r['run_steps_per_s']:,.0f} / {r['same_steps_per_s']:,.0f} = "
            f"{r['same_ratio']:.0%} | {r['run_steps_per_cpu_s']:,.0f} / "
            f"{r['alone_steps_per_cpu_s']:,.0f} = {r['cpu_ratio']:.0%} | {share} | "
            f"{r['load']:.1f} |")


HEADER = ("| scenario | status | sim time | real time | steps per CPU s: run / pybullet alone on "
          "the run's states | the same per wall s | steps per CPU s: run / pybullet alone on "
          "the start scene, standing | physics share of the run's CPU | load (1 min) |\n"
          "| --- | --- | --- | --- | --- | --- | --- | --- | --- |")


def child(code: Path, name: str, repeat: int, alone_steps: int) -> dict:
    """One scenario measured in a child process with the code of checkout ``code``."""
    env = dict(os.environ, PYTHONPATH=str(code))
    out = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--child", name,
                          "--repeat", str(repeat), "--alone-steps", str(alone_steps)],
                         cwd=code, env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--quick", action="store_true", help=f"only {', '.join(QUICK)}")
    ap.add_argument("--only", action="append", choices=list(DESCRIPTION))
    ap.add_argument("--against", type=Path, help="a checkout to compare with, side by side")
    ap.add_argument("--alone-steps", type=int, default=None)
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args()
    alone_steps = args.alone_steps or (1200 if args.quick else 2400)
    if args.child:  # one scenario, as JSON on the last line (for --against)
        print(json.dumps(measure([args.child], args.repeat, alone_steps)[0]))
        return
    sys.path.insert(0, str(ROOT))
    sys.path.insert(0, str(HERE))
    from results_io import machine, write_results
    names = args.only or list(QUICK if args.quick else DESCRIPTION)
    print(f"physics: {physics_steps_per_second():,.0f} steps/s "
          "(Husky+Kuka, table, 5 objects, 240 Hz)")
    sense, camera = perception_costs()
    print(f"perception: World.sense {sense * 1e3:.2f} ms per tick; one 480x360 camera image "
          f"{camera * 1e3:.0f} ms")
    results = {"machine": machine(), "quick": args.quick, "scenarios": []}
    print(HEADER)
    if args.against is None:
        rows = measure(names, args.repeat, alone_steps)
        for r in rows:
            print(row_text(r))
        results["scenarios"] = rows
    else:
        results["against"] = str(args.against)
        for name in names:  # before, after, alternating: both see the same load
            old = child(args.against.resolve(), name, args.repeat, alone_steps)
            new = child(ROOT, name, args.repeat, alone_steps)
            print(row_text(old, " (before)"), flush=True)
            print(row_text(new, " (after)"), flush=True)
            results["scenarios"].append({"name": name, "before": old, "after": new})
    write_results("sim", results)


if __name__ == "__main__":
    main()
