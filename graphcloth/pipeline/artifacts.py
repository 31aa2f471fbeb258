"""Files an episode leaves behind: plan JSON, per-step scores JSON, overlays and a video."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from graphcloth.draw import draw_graph, draw_plan
from graphcloth.io import write_image
from graphcloth.pipeline.results import EpisodeResult
from graphcloth.pipeline.runner import PerceptionRecord
from graphcloth.pipeline.video import write_video

__all__ = ["EpisodeRecorder"]


class EpisodeRecorder:
    """Collects overlays and video frames during an episode and writes them to ``out``.

    Pass :meth:`perceived` as ``on_perception`` and :meth:`frame` as ``on_frame`` (after
    :meth:`watch`) to :func:`~graphcloth.pipeline.run_fold_episode` or
    :func:`~graphcloth.pipeline.run_flatten_episode`.
    Per perception pass ``k`` it writes ``perception_k_rgb.png``, ``perception_k_mask.png``,
    ``perception_k_graph.png`` and ``perception_k_plan.png``.
    """

    def __init__(self, out: str | Path) -> None:
        self.out = Path(out)
        self.out.mkdir(parents=True, exist_ok=True)
        self.frames: list[np.ndarray] = []
        self._render = None

    def watch(self, render) -> None:
        """Record video frames from ``render() -> (H, W, 3) uint8`` at every :meth:`frame`."""
        self._render = render

    def frame(self) -> None:
        """Grab one video frame."""
        if self._render is not None:
            self.frames.append(self._render())

    def perceived(self, record: PerceptionRecord) -> None:
        """Write the overlays of one perception pass."""
        stem = self.out / f"perception_{record.step}"
        observation = record.observation
        write_image(observation.rgb, f"{stem}_rgb.png")
        write_image(observation.mask, f"{stem}_mask.png")
        write_image(draw_graph(observation.rgb, record.graph), f"{stem}_graph.png")
        write_image(draw_plan(observation.rgb, record.plan, record.graph), f"{stem}_plan.png")

    def finish(self, result: EpisodeResult, *, fps: float = 10.0) -> dict[str, Path]:
        """Write ``plan.json``, ``result.json`` and ``episode.mp4`` (if frames were grabbed)."""
        written = {"result": self.out / "result.json"}
        result.save(written["result"])
        if result.plan is not None:
            written["plan"] = self.out / "plan.json"
            result.plan.save(written["plan"])
        if self.frames:
            written["video"] = write_video(self.frames, self.out / "episode.mp4", fps=fps)
        return written
