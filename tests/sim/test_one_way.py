"""One way to do each thing in ``sim/`` (issue #14 item 8), held by reading the source: one
camera call, one inverse kinematics, one picture writer, and no built-in world imported by the
world or the arena helpers (a scenario carries its props)."""

from __future__ import annotations

import ast
from pathlib import Path

SIM = Path(__file__).resolve().parents[2] / "sim"


def _calls(name: str) -> dict[str, int]:
    """Module path -> how many calls of an attribute or function ``name`` it makes."""
    out = {}
    for path in sorted(SIM.rglob("*.py")):
        tree = ast.parse(path.read_text(), str(path))
        n = sum(1 for node in ast.walk(tree) if isinstance(node, ast.Call) and (
            getattr(node.func, "attr", None) == name or getattr(node.func, "id", None) == name))
        if n:
            out[str(path.relative_to(SIM))] = n
    return out


def test_one_camera():
    assert _calls("getCameraImage") == {"pictures/scene.py": 1}


def test_one_inverse_kinematics():
    assert _calls("calculateInverseKinematics") == {"robot.py": 1}
    assert _calls("arm_ik") == {"world.py": 1}  # every Command.arm_target, nothing else


def test_one_picture_writer():
    assert _calls("write_bytes") == {"pictures/__init__.py": 1}
    assert _calls("savefig") == {"pictures/__init__.py": 1}


def test_the_world_and_the_arena_import_no_built_in_world():
    for module in ("world.py", "arena.py"):
        tree = ast.parse((SIM / module).read_text())
        names = [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
        names += [n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
        assert not [m for m in names if m.startswith("sim.worlds")], module
