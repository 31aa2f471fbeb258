"""``graphcloth/GarmentFold-v0``: fold a garment by pick-and-places, rewarded per node placed."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from graphcloth.envs.base import GarmentEnv, StepOutcome
from robots.checks import StateError

__all__ = ["GarmentFoldEnv"]


class GarmentFoldEnv(GarmentEnv):
    """Fold a garment lying on the table, one pick-and-place (a half-circle carry) per step.

    A step runs as a fold step of :func:`~graphcloth.pipeline.run_fold_episode` does (the
    ``"arc"`` carry about the fold line, the over-fold, the grasp model of ``config``).
    Reward: the study's node placement score, 1.0 when the garment vertex the gripper held
    ends within ``config.place_radius`` (horizontally) of the place pixel's surface point and
    the step ran, else 0.0; over the study's plan it sums to the number of nodes placed. An
    episode is terminated only when the simulation diverges, and truncated after
    ``max_steps``.

    ``info`` adds ``placement_error_m`` (None when nothing was held) and ``placed``.
    :meth:`planned_action` gives the study's fold plan as actions.

    Parameters
    ----------
    category : str
        Garment category (default ``"short-sleeve-top"``); also the fold plan's.
    config : FoldConfig, optional
        Step settings (default ``FoldConfig()``).
    state : str
        Start state (default ``"flat"``).
    max_steps : int
        Steps before truncation (default 4, the longest plan of the study's garments).
    image_size, scene_options, render_mode
        As for :class:`~graphcloth.envs.base.GarmentEnv`; the garment is laid as the fold
        task lays it (:data:`~graphcloth.pipeline.scene.FOLD_LAYOUT`), ``scene_options``
        over that.
    """

    def __init__(
        self,
        category: str = "short-sleeve-top",
        *,
        config=None,
        state: str = "flat",
        max_steps: int = 4,
        image_size: tuple[int, int] = (160, 120),
        scene_options: Mapping[str, Any] | None = None,
        render_mode: str | None = None,
    ) -> None:
        from graphcloth.pipeline.config import FoldConfig, config_or_default

        config = config_or_default(config, FoldConfig)
        self.config = config
        self.plan = None
        self._plan_category: str | None = None
        self._first_mask: np.ndarray | None = None
        super().__init__(
            category, state=state, max_steps=max_steps, image_size=image_size,
            scene_options=scene_options, render_mode=render_mode,
        )  # fmt: skip

    def planned_action(self) -> np.ndarray:
        """The study's next fold as an action: step ``steps_taken`` of the fold plan made on
        the episode's first view (skeleton graph -> leaves onto parents, as
        ``FoldConfig(reperceive=False)`` runs it).

        Returns
        -------
        np.ndarray, shape (4,), float32
            ``[pick_x, pick_y, place_x, place_y]``, pixels.

        Raises
        ------
        ValueError
            Before :meth:`reset`, or after the plan's last step.
        graphcloth.graphs.GraphError, planners.task.PlanError
            No skeleton or no fold plan on the first view.
        """
        if self.scene is None:
            raise StateError("call reset() before planned_action()")
        if self.plan is None:
            from graphcloth.planning import fold_skeleton
            from planners.task import fold_plan

            skeleton = fold_skeleton(self._first_mask, category=self._plan_category)
            self.plan = fold_plan(skeleton, category=self._plan_category, up=self.config.up)
        if self.steps_taken >= len(self.plan.steps):
            raise StateError(f"the fold plan has {len(self.plan.steps)} steps and all were taken")
        return self._plan_action(self.plan.steps[self.steps_taken])

    def _step_options(self):
        return self.config.step_options()

    def _scene_fields(self, category: str) -> dict[str, Any]:
        from graphcloth.pipeline.scene import fold_scene_fields

        return fold_scene_fields(category, self.scene_options)

    def _begin(self) -> dict[str, Any]:
        self.plan = None
        self._plan_category = self.scene.config.category
        self._first_mask = self.observation.mask
        return {}

    def _score(self, outcome: StepOutcome) -> tuple[float, bool, dict[str, Any]]:
        from graphcloth.pipeline.scoring import placement_error

        record = outcome.record
        error = None
        if record.grasped_vertex is not None and record.place_target_m is not None:
            vertex = self.scene.cloth.vertices()[record.grasped_vertex]
            error = placement_error(vertex, np.array(record.place_target_m))
        placed = outcome.reason is None and error is not None and error <= self.config.place_radius
        info = {"placement_error_m": error, "placed": placed}
        return (1.0 if placed else 0.0), False, info
