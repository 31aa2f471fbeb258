"""Baxter in Pinocchio and MuJoCo: models, kinematics, cameras, scenes and cloth."""

import os

# MuJoCo picks its OpenGL backend when first imported: render offscreen on the CPU by default
os.environ.setdefault("MUJOCO_GL", "egl")
