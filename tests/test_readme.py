"""README.md opens with the two commands of a fresh machine, and CI runs the second one."""

from pathlib import Path

ROOT = Path(__file__).parent.parent


def _blocks():
    lines = (ROOT / "README.md").read_text().splitlines()
    blocks, current = [], None
    for line in lines:
        if line.strip() == "```sh":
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
