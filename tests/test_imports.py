"""Heavy libraries stay out of modules that do not need them, the layers import one way, and
importing the library changes nothing in the process (DESIGN.md, layers)."""

import os
import subprocess
import sys

import pytest

HEAVY = ("torch", "mujoco", "ompl", "pinocchio")
ROBOTS_MODULES = (
    "robots.baxter",
    "robots.baxter_joints",
    "robots.camera",
    "robots.cloth",
    "robots.cloth_disturbances",
    "robots.cloth_mesh",
    "robots.cloth_model",
    "robots.cloth_runtime",
    "robots.contacts",
    "robots.execution",
    "robots.geometry",
    "robots.kinematics",
    "robots.mujoco_baxter",
    "robots.obstacles",
    "robots.rendering",
    "robots.scene",
    "robots.simulation",
)
PLANNERS_MODULES = (
    "planners.motion",
    "planners.motion.execute",
    "planners.task",
    "planners.problems",
    "planners.problems.generate",
    "planners.testing",
)


def _run(code: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)


@pytest.mark.parametrize(
    ("statement", "heavy"),
    [
        ("import graphcloth.graphs", HEAVY),
        ("import graphcloth.masks, graphcloth.garments, planners.task", HEAVY),
        ("import graphcloth.cli; graphcloth.cli.build_parser()", HEAVY),
        # the planning side of the scene description needs Pinocchio/coal, not MuJoCo
        ("import robots.geometry, robots.obstacles", ("torch", "mujoco", "ompl")),
        # the MuJoCo side of Baxter and its simulation need no Pinocchio
        ("import robots.baxter_joints, robots.simulation", ("torch", "ompl", "pinocchio")),
    ],
)
def test_light_imports(statement, heavy):
    result = _run(f"import sys; {statement}; print([m for m in {heavy!r} if m in sys.modules])")
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"


@pytest.mark.parametrize(
    ("modules", "forbidden"),
    [(ROBOTS_MODULES, "graphcloth planners"), (PLANNERS_MODULES, "graphcloth")],
)
def test_layers_import_one_way(modules, forbidden):
    code = (
        f"import sys; import {', '.join(modules)};"
        f"print(sorted({{m.split('.')[0] for m in sys.modules}} & set({forbidden.split()!r})))"
    )
    result = _run(code)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"


def test_importing_the_library_leaves_the_environment_alone():
    # OpenCV's own import prepends its library folder to LD_LIBRARY_PATH (cv2/__init__.py):
    # imported before the snapshot, so that what is measured is what this library does
    code = (
        "import os, cv2; before = dict(os.environ);"
        f"import graphcloth, planners, robots, graphcloth.pipeline, {', '.join(ROBOTS_MODULES)},"
        f" {', '.join(PLANNERS_MODULES)};"
        "changed = sorted(k for k in set(before) | set(os.environ)"
        " if before.get(k) != os.environ.get(k)); print(changed)"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    result = _run(code, env)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"


def test_rendering_works_with_mujoco_gl_unset():
    # mujoco is imported first, as a user's script might, before any back end is chosen
    code = """
import mujoco, numpy as np
from robots.rendering import CameraRenderer, gl_backend
spec = mujoco.MjSpec()
spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.1, 0.1, 0.1], rgba=[1, 0, 0, 1])
spec.worldbody.add_camera(name="eye", pos=[0, 0, 1])
model = spec.compile()
data = mujoco.MjData(model)
mujoco.mj_forward(model, data)
with CameraRenderer(model, 48, 64) as renderer:
    rgb = renderer.rgb(data, "eye")
    depth = renderer.depth(data, "eye")
    geoms = renderer.segmentation(data, "eye")
print(gl_backend(), rgb.shape, int(rgb[24, 32, 0]) > 100, round(float(depth[24, 32]), 3),
      int(geoms[24, 32]), int(geoms[0, 0]))
"""
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    env.pop("DISPLAY", None)
    result = _run(code, env)
    assert result.returncode == 0, result.stderr
    # the box's top face is 0.9 m below the camera and fills the image centre
    assert result.stdout.split() == ["egl", "(48,", "64,", "3)", "True", "0.9", "0", "-1"]


def test_a_users_mujoco_gl_is_respected():
    code = "from robots.rendering import gl_backend; print(gl_backend())"
    env = dict(os.environ, MUJOCO_GL="osmesa")
    result = _run(code, env)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "osmesa"
    result = _run(code, dict(os.environ, MUJOCO_GL="off"))
    assert result.returncode != 0
    assert "rendering is turned off" in result.stderr
