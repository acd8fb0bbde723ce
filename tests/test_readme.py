"""README.md opens with the two commands of a fresh machine, CI runs the second one, and its
Python example runs as written."""

import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).parent.parent


def _blocks(language: str = "sh"):
    lines = (ROOT / "README.md").read_text().splitlines()
    blocks, current = [], None
    for line in lines:
        if line.strip() == f"```{language}":
            current = []
        elif line.strip() == "```" and current is not None:
            blocks.append(current)
            current = None
        elif current is not None:
            current.append(line)
    return blocks


def test_first_command_runs_the_demo_second_the_tests():
    demo, tests = _blocks()[:2]
    assert "taskkb demo" in demo[0] and "pip install" in demo[0]
    assert "pytest" in tests[0] and ".[test]" in tests[0]


def test_ci_runs_the_readme_test_command():
    ci = (ROOT / ".ci" / "run").read_text()
    assert "README.md" in ci and "bash -c \"$test_command\"" in ci


def test_the_python_example_runs_as_written(tmp_path):
    """Whatever the README's Python block says is run, in a fresh directory (so a relative KB
    path lands there), as a reader would paste it; where a ``print(...)`` line's comment starts
    with a number, the printed line starts with that number."""
    blocks = _blocks("python")
    assert blocks, "README.md has no ```python block"
    block = blocks[0]
    code = "\n".join(block)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                       text=True, timeout=300, env=env)
    assert r.returncode == 0, r.stderr[-2000:]
    printed = r.stdout.splitlines()
    claims = [m.group(1) for line in block if line.lstrip().startswith("print(")
              for m in [re.search(r"#\s*(-?\d+(?:\.\d+)?)", line)] if m]
    for claim in claims:
        assert any(p.startswith(claim) for p in printed), (claim, printed)
    assert len(printed) >= len([b for b in block if b.lstrip().startswith("print(")])
