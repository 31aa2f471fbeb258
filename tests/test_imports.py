"""Heavy libraries stay out of modules that do not need them (DESIGN.md, layers)."""

import subprocess
import sys

import pytest

HEAVY = ("torch", "mujoco", "ompl", "pinocchio")


@pytest.mark.parametrize(
    "statement",
    [
        "import graphcloth.graphs",
        "import graphcloth.masks, graphcloth.garments, planners.task",
        "import graphcloth.cli; graphcloth.cli.build_parser()",
    ],
)
def test_light_imports(statement):
    code = f"import sys; {statement}; print([m for m in {HEAVY!r} if m in sys.modules])"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"


@pytest.mark.parametrize(
    ("statement", "forbidden"),
    [
        (
            "import robots.baxter, robots.scene, robots.cloth, robots.kinematics",
            "graphcloth planners",
        ),
        ("import planners.motion, planners.task, planners.problems", "graphcloth"),
    ],
)
def test_layers_import_one_way(statement, forbidden):
    code = (
        f"import sys; {statement};"
        f"print(sorted({{m.split('.')[0] for m in sys.modules}} & set({forbidden.split()!r})))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"
