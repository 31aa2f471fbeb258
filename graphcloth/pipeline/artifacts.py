"""Files an episode leaves behind: plan JSON, per-step scores JSON, overlays and a video.

The video (``episode.mp4``, H.264) is written while the episode runs. Each frame shows the
robot view beside the overhead perception view with the current plan step drawn. The robot
view is rendered at :attr:`VideoFraming.size` from the scene's video camera, which
:func:`frame_video_camera` moves close enough that the garment fills a good part of the
picture.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from graphcloth.draw import draw_graph, draw_plan
from graphcloth.io import write_image
from graphcloth.pipeline.results import EpisodeResult
from graphcloth.pipeline.runner import PerceptionRecord
from graphcloth.pipeline.scene import VIDEO_CAMERA, GarmentScene
from graphcloth.pipeline.video import VideoWriter, side_by_side
from robots.checks import ArgumentTypeError, ArgumentValueError

__all__ = ["EpisodeRecorder", "RobotView", "VideoFraming", "frame_video_camera"]


@dataclass(frozen=True)
class VideoFraming:
    """Where the video camera looks at and from, relative to the garment's centre on the table.

    Attributes
    ----------
    target_height : float
        The camera looks at the point this high above the garment's centre (the scene's
        ``position``) on the table top, metres (default 0.12: the grippers working over the
        garment stay in the picture).
    offset : tuple of float
        Camera position minus its target, world frame, metres (default 0.6 m across the table
        from Baxter, 0.55 m up: the half-size garments span about half the picture's width).
    fovy : float
        Vertical field of view, degrees (default 45).
    size : tuple of int
        Robot view (width, height), pixels, both even (default 640 x 480).
    """

    target_height: float = 0.12
    offset: tuple[float, float, float] = (0.6, 0.0, 0.55)
    fovy: float = 45.0
    size: tuple[int, int] = (640, 480)

    def __post_init__(self) -> None:
        if len(self.offset) != 3 or not np.linalg.norm(self.offset) > 0:
            raise ArgumentValueError(f"offset must be a non-zero 3-vector, got {self.offset}")
        if not 0 < self.fovy < 180:
            raise ArgumentValueError(f"fovy must lie in (0, 180) degrees, got {self.fovy}")
        if len(self.size) != 2 or any(s < 2 or s % 2 for s in self.size):
            raise ArgumentValueError(
                f"size must be (width, height), both even and >= 2, got {self.size}"
            )


def frame_video_camera(scene: GarmentScene, framing: VideoFraming) -> None:
    """Move the scene's video camera (:data:`VIDEO_CAMERA`) to ``framing``, in place.

    The camera is only looked through, so this changes no physics and no perception.
    """
    import mujoco

    from robots.camera import look_at
    from robots.geometry import UP, quaternion_from_rotation

    model, data = scene.simulation.model, scene.simulation.data
    camera = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, VIDEO_CAMERA)
    target = np.array([*scene.position, scene.table_top_z + framing.target_height])
    eye = target + np.asarray(framing.offset, float)
    model.cam_pos[camera] = eye
    model.cam_quat[camera] = quaternion_from_rotation(look_at(eye, target, up=UP)[:3, :3])
    model.cam_fovy[camera] = framing.fovy
    mujoco.mj_camlight(model, data)


class RobotView:
    """Renders the scene's video camera at ``framing.size`` (call :meth:`close` when done).

    Parameters
    ----------
    scene : GarmentScene
        Its video camera is moved to ``framing`` (:func:`frame_video_camera`).
    framing : VideoFraming, optional
        Default ``VideoFraming()``.
    """

    def __init__(self, scene: GarmentScene, framing: VideoFraming | None = None) -> None:
        from robots.rendering import CameraRenderer

        self.framing = VideoFraming() if framing is None else framing
        model = scene.simulation.model
        width, height = self.framing.size
        limit = (model.vis.global_.offwidth, model.vis.global_.offheight)
        if width > limit[0] or height > limit[1]:
            raise ArgumentValueError(
                f"the scene renders offscreen at most {limit[0]}x{limit[1]} pixels, asked for "
                f"{width}x{height}: make the scene with a video_size at least this large"
            )
        frame_video_camera(scene, self.framing)
        self._data = scene.simulation.data
        self._renderer = CameraRenderer(model, height, width)

    def __call__(self) -> np.ndarray:
        """The current robot view, RGB (H, W, 3) uint8."""
        return self._renderer.rgb(self._data, VIDEO_CAMERA)

    def close(self) -> None:
        """Release the renderer's OpenGL context."""
        self._renderer.close()


def perception_panel(record: PerceptionRecord, step: int | None) -> np.ndarray:
    """The overhead view of ``record`` with its graph, its plan and plan step ``step`` drawn
    thick in white (None: no step is current).

    Returns
    -------
    np.ndarray, shape (H, W, 3), uint8
    """
    canvas = draw_plan(record.observation.rgb, record.plan, record.graph)
    if step is not None and step < len(record.plan.steps):
        current = record.plan.steps[step]
        pick = tuple(int(round(c)) for c in current.pick.xy)
        place = tuple(int(round(c)) for c in current.place.xy)
        thickness = max(canvas.shape[0] // 120, 2)
        cv2.arrowedLine(canvas, pick, place, (255, 255, 255), thickness, cv2.LINE_AA, 0, 0.2)
        cv2.putText(
            canvas, f"step {step + 1}/{len(record.plan.steps)}", (8, 8 + 10 * thickness),
            cv2.FONT_HERSHEY_SIMPLEX, 0.25 * thickness, (255, 255, 255), thickness, cv2.LINE_AA,
        )  # fmt: skip
    return canvas


class EpisodeRecorder:
    """Writes an episode's overlays as they are made and its video as it is recorded, to ``out``.

    Pass :meth:`perceived` as ``on_perception`` and :meth:`frame` as ``on_frame`` (after
    :meth:`watch`) to :func:`~graphcloth.pipeline.run_fold_episode` or
    :func:`~graphcloth.pipeline.run_flatten_episode`, then call :meth:`finish` (or use it as a
    context manager, which closes the video if the episode raises).
    Per perception pass ``k`` it writes ``perception_k_rgb.png``, ``perception_k_mask.png``,
    ``perception_k_graph.png`` and ``perception_k_plan.png``.

    The video frame is the robot view, and beside it (once the first perception pass came)
    the last perception view with its plan and the current step drawn: step ``k`` of a plan
    seen again at step ``k`` (a fold re-grounded in each view), step 0 of a plan made anew
    (flattening plans each step). A fold run without re-perception shows its first view and
    plan throughout, the first step marked.

    Parameters
    ----------
    out : path
        Output folder (created).
    fps : float
        Video frames per second (> 0); episodes call :meth:`frame` about every 0.2 simulated
        seconds, so 10 plays them twice as fast as simulated.
    """

    def __init__(self, out: str | Path, *, fps: float = 10.0) -> None:
        self.out = Path(out)
        self.out.mkdir(parents=True, exist_ok=True)
        self.video = VideoWriter(self.out / "episode.mp4", fps=fps)
        self._render: Callable[[], np.ndarray] | None = None
        self._view: RobotView | None = None
        self._panel: np.ndarray | None = None
        self._last_plan = None

    def watch(
        self, source: GarmentScene | Callable[[], np.ndarray], framing: VideoFraming | None = None
    ) -> None:
        """Record video frames at every :meth:`frame`.

        Parameters
        ----------
        source : GarmentScene or callable
            A scene: its robot view is rendered with ``framing`` (:class:`RobotView`). A
            callable: ``source() -> (H, W, 3) uint8`` gives the robot view as it is.
        framing : VideoFraming, optional
            Only with a scene (default ``VideoFraming()``).
        """
        if isinstance(source, GarmentScene):
            self._view = RobotView(source, framing)
            self._render = self._view
        elif callable(source):
            if framing is not None:
                raise ArgumentValueError("framing applies to a scene, not to a render callable")
            self._render = source
        else:
            raise ArgumentTypeError(f"source must be a GarmentScene or a callable, got {source!r}")

    def frame(self) -> None:
        """Render and encode one video frame (nothing before :meth:`watch`)."""
        if self._render is None:
            return
        robot = self._render()
        # before the first perception pass the panel is black
        panel = np.zeros_like(robot) if self._panel is None else self._panel
        self.video.append(side_by_side(robot, panel))

    def perceived(self, record: PerceptionRecord) -> None:
        """Write the overlays of one perception pass; its view becomes the video's panel."""
        stem = self.out / f"perception_{record.step}"
        observation = record.observation
        write_image(observation.rgb, f"{stem}_rgb.png")
        write_image(observation.mask, f"{stem}_mask.png")
        write_image(draw_graph(observation.rgb, record.graph), f"{stem}_graph.png")
        write_image(draw_plan(observation.rgb, record.plan, record.graph), f"{stem}_plan.png")
        step = record.step if record.plan is self._last_plan else 0
        self._last_plan = record.plan
        self._panel = perception_panel(record, step)

    def finish(self, result: EpisodeResult) -> dict[str, Path]:
        """Write ``plan.json`` and ``result.json`` and close ``episode.mp4`` (kept only if a
        frame was recorded); returns what was written."""
        written = {"result": self.out / "result.json"}
        result.save(written["result"])
        if result.plan is not None:
            written["plan"] = self.out / "plan.json"
            result.plan.save(written["plan"])
        self.close()
        if self.video.frame_count:
            written["video"] = self.video.path
        return written

    def close(self) -> None:
        """Close the video file and the robot view's renderer (idempotent)."""
        self.video.close()
        if self._view is not None:
            self._view.close()
            self._view = None

    def __enter__(self) -> EpisodeRecorder:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
