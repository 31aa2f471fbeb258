"""graphcloth: graph-based task and motion planning on garments."""

import os

# MuJoCo picks its OpenGL back end when first imported: offscreen EGL (CPU rendering through
# Mesa) unless the user chose one.
os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"
