"""How far a fold's held node moves after the gripper lets go, and which way.

Run: ``PYTHONPATH=. python benchmarks/release_motion.py GARMENT SEED [STATE] [CONFIG_JSON]``,
e.g. ``... short-sleeve-top 1 flat '{"release_pause_s": 0.0}'`` (CONFIG_JSON: FoldConfig
fields to change). Tuning seeds only: the held-out figures come from
``graphcloth experiment fold``.

One simulated fold episode; for each step the held vertex is followed from the release to the
end of the settling (sampled every 0.05 simulated s). One JSON line: the episode's CPU seconds
(``time.process_time``), its fraction placed, and per step (cm): the final placement error,
the held vertex's height above the table at the release and at the end, how far it moved after
the release (``move``; ``move_along``: along the carry, from pick towards place, negative =
sprang back; ``move_first_0.2s``), where it was along the carry relative to the target at the
release (``at_release_along``) and at the end (``end_along``), and the step's cause.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time

import numpy as np
import torch

from graphcloth.pipeline.config import FoldConfig
from graphcloth.pipeline.folding import run_fold_episode
from graphcloth.pipeline.scene import make_scene


def _follow_releases(scene) -> list[dict]:
    """Wrap the scene's release and settling so that each release's vertex path is recorded.

    The settling itself runs as in the episode (one wait, its own rest test); the held
    vertex is read after each of its simulation steps' chunks (every 0.05 simulated s).
    """
    cloth, settle, simulation = scene.cloth, scene.settle, scene.simulation
    release, step = cloth.release, simulation.step
    paths: list[dict] = []
    pending: dict = {}

    def recording_release(arm: str) -> list[int]:
        held = cloth.grasped(arm)
        if held:
            pending.update(vertex=held[0], path=[cloth.vertices()[held[0]].copy()],
                           times=[simulation.time])  # fmt: skip
        return release(arm)

    def recording_step(n: int = 1) -> None:
        step(n)
        if pending.get("settling"):
            pending["path"].append(cloth.vertices()[pending["vertex"]].copy())
            pending["times"].append(simulation.time)

    def recording_settle(duration: float):
        if "vertex" not in pending:
            return settle(duration)
        pending["settling"] = True
        try:
            return settle(duration)
        finally:
            times = np.array(pending["times"])
            paths.append({"vertex": pending["vertex"], "path": np.array(pending["path"]),
                          "times": times - times[0]})  # fmt: skip
            pending.clear()

    cloth.release = recording_release
    simulation.step = recording_step
    scene.settle = recording_settle
    return paths


def _step_row(step, path: dict | None, table_z: float) -> dict:
    row = {"index": step.index, "error": step.error_m, "cause": step.cause}
    if path is None or step.place_target_m is None:
        return row
    points = path["path"]
    target, pick = np.array(step.place_target_m), np.array(step.pick_target_m)
    along = (target - pick)[:2] / np.linalg.norm((target - pick)[:2])
    move = points[-1, :2] - points[0, :2]
    at = min(int(np.searchsorted(path["times"], 0.2 - 1e-9)), len(points) - 1)
    early = points[at, :2] - points[0, :2]
    row.update(
        z_release=points[0, 2] - table_z,
        z_end=points[-1, 2] - table_z,
        move=float(np.linalg.norm(move)),
        move_along=float(move @ along),
        move_first_0_2s=float(np.linalg.norm(early)),
        at_release_along=float((points[0, :2] - target[:2]) @ along),
        end_along=float((points[-1, :2] - target[:2]) @ along),
    )
    return row


def main(argv: list[str]) -> None:
    torch.set_num_threads(1)
    garment, seed = argv[0], int(argv[1])
    state = argv[2] if len(argv) > 2 else "flat"
    changes = json.loads(argv[3]) if len(argv) > 3 else {}
    config = dataclasses.replace(FoldConfig(), **changes)
    with make_scene(garment, seed=seed, state=state) as scene:
        paths = _follow_releases(scene)
        began = time.process_time()
        result = run_fold_episode(scene, config, category=garment)
        cpu = time.process_time() - began
        table_z = scene.table_top_z
    released = iter(paths)
    rows = [
        _step_row(step, next(released, None) if step.grasped_vertex is not None else None, table_z)
        for step in result.steps
    ]
    print(
        json.dumps(
            {
                "garment": garment, "seed": seed, "state": state, "config": changes,
                "cpu_s": round(cpu, 1), "placed": result.correct_fraction,
                "steps": [
                    {k: round(100 * v, 1) if isinstance(v, float) else v for k, v in r.items()}
                    for r in rows
                ],
            }
        )
    )  # fmt: skip


if __name__ == "__main__":
    main(sys.argv[1:])
