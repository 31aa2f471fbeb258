"""Task planning (fold, flatten, pick plans over graph nodes) and Baxter motion planning."""

import os

# MuJoCo picks its OpenGL back end when first imported (see robots/__init__.py).
os.environ.setdefault("MUJOCO_GL", "egl")
