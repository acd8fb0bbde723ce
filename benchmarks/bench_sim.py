"""Simulation benchmark for issue 3 ("the robot and the executor").

Measures, headless (pybullet DIRECT, 240 Hz physics, 10 Hz control):

* raw physics: steps per second for the Husky + Kuka with a table and 5 objects (DESIGN.md's
  reference figure: ~5,000 steps/s on this kind of machine);
* the lab scenario's real-time factor (sim seconds per wall second) for the two seed-000
  experiments, run through ``sim.runner.run`` exactly as ``POST /run`` does: Patrol the lab
  (fig. 9 schedule) and Give the lab tour (fig. 15 schedule);
* the cost of one control tick's perception (``World.sense``) and of a TinyRenderer camera
  image, to show why perception reads the simulation state.

Run: ``python benchmarks/bench_sim.py`` (``--repeat N`` to take the best of N runs).
"""

from __future__ import annotations

import argparse
import importlib
import time

import pybullet as p

from kb import KnowledgeBase
from sim import runner
from sim.pictures.scene import scene_image
from sim.scenario import scenario_from
from sim.world import World
from sim.worlds.lab import lab_tasks

lab_demo = importlib.import_module("service.scenarios.10_lab")


def physics_steps_per_second(steps: int = 4800) -> float:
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
    with World(scenario_from({"world": "lab", "people": lab_demo.PATROL_PEOPLE})) as w:
        t = time.perf_counter()
        for _ in range(n):
            w.sense()
        sense = (time.perf_counter() - t) / n
        t = time.perf_counter()
        scene_image(w)
        camera = time.perf_counter() - t
    return sense, camera


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    print(f"physics: {physics_steps_per_second():,.0f} steps/s "
          "(Husky+Kuka, table, 5 objects, 240 Hz)")
    sense, camera = perception_costs()
    print(f"perception: World.sense {sense * 1e3:.2f} ms per tick; one 480x360 camera image "
          f"{camera * 1e3:.0f} ms")
    with KnowledgeBase.open(None) as kb:
        for s in lab_tasks():
            kb.save(s)
        for label, people, robot in (("patrol the lab", lab_demo.PATROL_PEOPLE, "lab center"),
                                      ("give the lab tour", lab_demo.TOUR_PEOPLE, "door")):
            best = None
            for _ in range(args.repeat):
                r = runner.run(kb, label, {"world": "lab", "robot": {"at": robot},
                                           "people": people}, max_time=300)
                best = r if best is None or r.wall_time < best.wall_time else best
            print(f"{label}: {best.status}, {best.sim_time:.1f} sim s in {best.wall_time:.2f} "
                  f"wall s = {best.sim_time / best.wall_time:.1f}x real time "
                  f"({best.sim_time * 240 / best.wall_time:,.0f} physics steps/s incl. control)")


if __name__ == "__main__":
    main()
