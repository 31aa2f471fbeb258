import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

USER_TEST = """
from planners.motion import MotionPlanner


def test_user_planner(motion_problem, motion_robot, motion_checks):
    plan = MotionPlanner(motion_robot).plan(motion_problem.start, motion_problem.goal)
    motion_checks.assert_collision_free(plan.trajectory, motion_robot)
    motion_checks.assert_within_limits(plan.trajectory, motion_robot)
    motion_checks.assert_reaches(plan.trajectory, motion_problem.goal)
    motion_checks.assert_executes(plan.trajectory, motion_robot)
"""


def test_plugin_runs_a_user_test_on_every_problem_of_a_set(tmp_path):
    (tmp_path / "test_user.py").write_text(USER_TEST)
    environment = dict(os.environ, PYTHONPATH=str(ROOT))
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            "-q",
            "-p",
            "planners.testing.pytest_plugin",
            "--motion-problems",
            "other_arm",
            "-p",
            "no:cacheprovider",
            "test_user.py",
        ],
        cwd=tmp_path,
        env=environment,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert "4 passed" in result.stdout
