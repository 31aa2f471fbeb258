"""Baxter in Pinocchio and MuJoCo: models, kinematics, cameras, scenes and cloth."""
