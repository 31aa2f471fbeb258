"""What the garment environments share: the scene per episode, the spaces, one pick-and-place.

An episode's scene is built at :meth:`GarmentEnv.reset` by
:func:`~graphcloth.pipeline.scene.make_scene`, seeded from the environment's ``np_random``
(Gymnasium's seeding: ``reset(seed=s)`` makes the same garment, and the same motion plans, for
the same ``s``). A step grounds the action's pixels in the last observation and runs the
episodes' pick-and-place (:func:`graphcloth.pipeline.step.run_step`): depth -> grasp targets
-> IK + OMPL -> MuJoCo.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from planners.task import Step, Target
from robots.checks import ArgumentValueError

__all__ = ["NO_NODE", "GarmentEnv", "StepOutcome"]

#: The node of a pick or place given as pixels only (no graph node).
NO_NODE = -1

_SEED_LIMIT = 2**31 - 1
#: A pick counts as on the garment when a mask pixel lies within this many pixels (a contour
#: node resampled along the outline can round to the pixel just outside it).
_ON_GARMENT_PX = 2


@dataclass(frozen=True)
class StepOutcome:
    """What one pick-and-place did, as :meth:`GarmentEnv.step` reports it.

    Attributes
    ----------
    reason : str or None
        Why the step failed (perception, motion planning, nothing grasped, grasp slipped,
        simulation unstable); None when it ran.
    unstable : bool
        The simulation diverged: the episode is over.
    record : graphcloth.pipeline.results.StepResult
        The step's record (arm, targets, grasped vertex, timings).
    """

    reason: str | None
    unstable: bool
    record: Any


class GarmentEnv(gymnasium.Env, ABC):
    """A Baxter workcell with one simulated garment, acted on by pick-and-places in pixels.

    Subclasses (:class:`~graphcloth.envs.fold.GarmentFoldEnv`,
    :class:`~graphcloth.envs.flatten.GarmentFlattenEnv`) say what a step is worth.

    Observation: ``{"rgb": (H, W, 3) uint8, "depth": (H, W) float32 metres}``, the overhead
    view at ``image_size`` (depth within the camera's far plane, 4.5 m). Action:
    ``[pick_x, pick_y, place_x, place_y]`` float32 pixels of that view (column, row), within
    the image. A pick off the garment mask grasps nothing:
    the arm does not move and the step fails with that reason.

    Parameters
    ----------
    category : str
        Garment category of every episode (``reset(options={"category": ...})`` changes it
        for one episode).
    state : str
        Start state of the garment (:data:`~graphcloth.pipeline.scene.GARMENT_STATES`).
    max_steps : int
        An episode is truncated after this many steps (>= 1).
    image_size : tuple of int
        Overhead image (width, height), pixels (default 160 x 120: fast to render and
        segment; the episodes use 640 x 480).
    scene_options : mapping, optional
        Further :class:`~graphcloth.pipeline.scene.SceneConfig` fields (e.g. ``edge_length``,
        ``self_collision``, ``settle_s``) and ``cache`` (MuJoCo mesh cache folder).
    render_mode : str, optional
        ``"rgb_array"``: :meth:`render` returns the robot view beside the overhead view.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 5}

    def __init__(
        self,
        category: str,
        *,
        state: str,
        max_steps: int,
        image_size: tuple[int, int] = (160, 120),
        scene_options: Mapping[str, Any] | None = None,
        render_mode: str | None = None,
    ) -> None:
        from graphcloth.garments import CATEGORIES
        from graphcloth.pipeline.scene import GARMENT_STATES
        from graphcloth.pipeline.workcell import pipeline_workcell

        if category not in CATEGORIES:
            raise ArgumentValueError(
                f"unknown category {category!r}; expected one of {sorted(CATEGORIES)}"
            )
        if state not in GARMENT_STATES:
            raise ArgumentValueError(f"state must be one of {GARMENT_STATES}, got {state!r}")
        if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1:
            raise ArgumentValueError(f"max_steps must be an integer >= 1, got {max_steps!r}")
        if len(image_size) != 2 or any(
            isinstance(s, bool) or not isinstance(s, int) or s < 16 for s in image_size
        ):
            raise ArgumentValueError(
                f"image_size must be (width, height), integers >= 16, got {image_size}"
            )
        options = dict(scene_options or {})
        for name in ("category", "seed", "state", "image_size"):
            if name in options:
                raise ArgumentValueError(
                    f"scene_options cannot set {name!r}: it is an argument of the env"
                )
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ArgumentValueError(
                f"render_mode must be one of {self.metadata['render_modes']} or None, got "
                f"{render_mode!r}"
            )
        self.category, self.state, self.max_steps = category, state, max_steps
        self.image_size = (int(image_size[0]), int(image_size[1]))
        self.scene_options = options
        self.render_mode = render_mode
        width, height = self.image_size
        # depth is rendered between the overhead camera's near and far planes
        far = pipeline_workcell((0.0, 0.0), self.image_size).overhead().far
        self.observation_space = spaces.Dict(
            {
                "rgb": spaces.Box(0, 255, (height, width, 3), np.uint8),
                "depth": spaces.Box(0.0, far, (height, width), np.float32),
            }
        )
        self.action_space = spaces.Box(
            low=np.zeros(4, np.float32),
            high=np.array([width - 1, height - 1, width - 1, height - 1], np.float32),
            dtype=np.float32,
        )
        self.scene = None
        self.observation = None
        self.steps_taken = 0
        self._episode_seed = 0
        self._view = None

    # -- what a task adds --------------------------------------------------------------------

    @abstractmethod
    def _step_options(self):
        """The :class:`~graphcloth.pipeline.config.StepOptions` of one step."""

    @abstractmethod
    def _begin(self) -> dict[str, Any]:
        """Task state at the start of an episode; returns the task's part of ``info``."""

    @abstractmethod
    def _score(self, outcome: StepOutcome) -> tuple[float, bool, dict[str, Any]]:
        """(reward, terminated, the task's part of ``info``) after a step."""

    # -- Gymnasium ---------------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Build a new scene and return its overhead view.

        Parameters
        ----------
        seed : int, optional
            Seeds ``np_random``, from which the garment's shape (and disturbance) and the
            motion planners' seeds are drawn.
        options : dict, optional
            ``{"category": str, "state": str}`` for this episode (default: the env's).

        Returns
        -------
        observation : dict
        info : dict
            ``coverage`` (covered / flat area), ``scene_seed``, ``category``, ``reason``
            (None) and the task's entries.
        """
        from graphcloth.pipeline.scene import make_scene

        super().reset(seed=seed)
        options = dict(options or {})
        unknown = sorted(set(options) - {"category", "state"})
        if unknown:
            raise ArgumentValueError(
                f"unknown reset option(s) {unknown}; expected category and state"
            )
        category = options.get("category", self.category)
        state = options.get("state", self.state)
        self._check_state(state)
        self.close()
        scene_seed = int(self.np_random.integers(_SEED_LIMIT))
        self._episode_seed = int(self.np_random.integers(_SEED_LIMIT - 3 * self.max_steps))
        self.scene = make_scene(
            category, seed=scene_seed, state=state, image_size=self.image_size,
            **self._scene_fields(category),
        )  # fmt: skip
        self.observation = self.scene.observe()
        self.steps_taken = 0
        info = {
            "coverage": self.scene.coverage(), "scene_seed": scene_seed, "category": category,
            "reason": None, **self._begin(),
        }  # fmt: skip
        return self._observation(), info

    def _scene_fields(self, category: str) -> dict[str, Any]:
        """The SceneConfig fields of an episode of ``category``: ``scene_options`` (the
        fold env lays garments as the fold task does under them)."""
        return dict(self.scene_options)

    def step(
        self, action: np.ndarray
    ) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        """Pick the garment at the action's pick pixel and place that point at its place pixel.

        Returns
        -------
        observation : dict
            The overhead view after the step.
        reward : float
            The task's (see the subclass).
        terminated : bool
            The task is done, or the simulation diverged.
        truncated : bool
            ``max_steps`` steps were taken.
        info : dict
            ``coverage``, ``reason`` (why the step failed, None when it ran), ``step`` (its
            index) and the task's entries.
        """
        if self.scene is None:
            raise gymnasium.error.ResetNeeded("call reset() before step()")
        pick, place = self._pixels(action)
        outcome = self.run_pick_and_place(Step(Target(NO_NODE, pick), Target(NO_NODE, place)))
        reward, terminated, task_info = self._score(outcome)
        info = {
            "coverage": self.scene.coverage(), "reason": outcome.reason,
            "step": outcome.record.index, **task_info,
        }  # fmt: skip
        self.steps_taken += 1
        truncated = self.steps_taken >= self.max_steps and not terminated
        return self._observation(), float(reward), terminated or outcome.unstable, truncated, info

    def render(self) -> np.ndarray | None:
        """With ``render_mode="rgb_array"``: the robot view (640 x 480) beside the overhead
        view, RGB (480, 1280, 3) uint8; else None."""
        if self.render_mode is None or self.scene is None:
            return None
        from graphcloth.pipeline.artifacts import RobotView
        from graphcloth.pipeline.video import side_by_side

        if self._view is None:
            self._view = RobotView(self.scene)
        return side_by_side(self._view(), self.observation.rgb)

    def close(self) -> None:
        """Free the scene's renderers (a later :meth:`reset` builds a new scene)."""
        if self._view is not None:
            self._view.close()
            self._view = None
        if self.scene is not None:
            self.scene.close()
            self.scene = None

    # -- shared machinery --------------------------------------------------------------------

    def run_pick_and_place(self, step: Step) -> StepOutcome:
        """Run one plan step (pixels of :attr:`observation`) and look again.

        The step goes through :func:`graphcloth.pipeline.step.run_step` with this task's step
        options; :attr:`observation` becomes the view after it.
        """
        from graphcloth.pipeline.results import StepResult
        from graphcloth.pipeline.step import StepFailed, run_step
        from robots.simulation import SimulationError

        k = self.steps_taken
        record = StepResult(k, step.pick.node, step.place.node, step.pick.xy, step.place.xy)
        column, row = (int(round(c)) for c in step.pick.xy)
        unstable = False
        r = _ON_GARMENT_PX
        if not self.observation.mask[
            max(row - r, 0) : row + r + 1, max(column - r, 0) : column + r + 1
        ].any():
            record.reason = (
                f"perception: the pick pixel ({column}, {row}) is not on the garment (no garment "
                f"pixel within {r} px): nothing to grasp"
            )
            return StepOutcome(record.reason, unstable, record)
        try:
            run_step(
                self.scene, self.observation, step, record, options=self._step_options(),
                seed=self._episode_seed + 3 * k,
            )  # fmt: skip
        except StepFailed as error:
            record.reason = str(error)
        except SimulationError as error:
            record.reason = f"simulation unstable: {error}"
            unstable = True
        self.observation = self.scene.observe()
        return StepOutcome(record.reason, unstable, record)

    def _check_state(self, state: str) -> None:
        from graphcloth.pipeline.scene import GARMENT_STATES

        if state not in GARMENT_STATES:
            raise ArgumentValueError(f"state must be one of {GARMENT_STATES}, got {state!r}")

    def _pixels(self, action: np.ndarray) -> tuple[tuple[float, float], tuple[float, float]]:
        """The pick and place pixels of a valid action."""
        values = np.asarray(action, dtype=float)
        if values.shape != (4,):
            raise ArgumentValueError(
                f"an action is [pick_x, pick_y, place_x, place_y], got shape {values.shape}"
            )
        if not np.all(np.isfinite(values)):
            raise ArgumentValueError(f"action must be finite, got {values}")
        high = self.action_space.high
        if np.any(values < 0) or np.any(values > high):
            raise ArgumentValueError(
                f"action {values.tolist()} lies outside the image: x in [0, {high[0]:g}], "
                f"y in [0, {high[1]:g}] pixels"
            )
        return (values[0], values[1]), (values[2], values[3])

    def _observation(self) -> dict[str, np.ndarray]:
        return {
            "rgb": np.array(self.observation.rgb, np.uint8),
            "depth": np.array(self.observation.depth, np.float32),
        }

    @staticmethod
    def _plan_action(step: Step) -> np.ndarray:
        """A plan step as an action."""
        return np.array([*step.pick.xy, *step.place.xy], np.float32)
