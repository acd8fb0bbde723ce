"""The world and the robot: a pybullet Husky+Kuka, its behaviors, perception, scenarios, and
the executors that run stored structures on it (seed 000 section III: every activity runs as
``(status, command) = activity(sensors, command)``).

Start with ``sim/activity.py`` (the interface), ``sim/executors.py`` (registering an executor
for a kind), ``sim/world.py`` and ``sim/worlds/`` (scenarios), ``sim/runner.py`` (one run);
``docs/executor.md`` describes them and the semantics chosen. Nothing here imports
``service/``; the KB is used only through its Python API.
"""
