"""The filter chain's options of one bin-picking pick: the pinch's descent from the overhead
depth image, the scene's margins, the last failed grasp and the cart's walls (for
:func:`graphcloth.grasp.box_grasps.grasp_boxes`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from graphcloth.pipeline.bin_scene import BinScene

__all__ = ["chain_filters", "pinch_descent"]


def pinch_descent(scene: BinScene, view, *, parted: bool = True):
    """The :class:`~graphcloth.pipeline.bin_pinch.PinchDescent` of an overhead view: the
    scene's layer spacing, the fingertips' lowest reach from the arm's lowest grasp, and the
    config's ``pinch_step`` (with ``parted``; False: none, the whole box is the item's).

    Parameters
    ----------
    scene : BinScene
    view : robots.pile_view.PileView
    parted : bool
        Part the item's pixels at ``scene.config.pinch_step`` (when it is set).
    """
    from graphcloth.pipeline.bin_pinch import PinchDescent
    from robots.pile_grasp import BAXTER_GRIPPER

    config = scene.config
    world = view.camera.depth_to_points(view.depth)
    lowest = scene.cart.floor_z + config.lowest_grasp - BAXTER_GRIPPER.pad_length / 2.0
    step = config.pinch_step if parted else None
    return PinchDescent(
        world, view.camera.focal, view.depth, config.layer_spacing, lowest, step=step
    )


def chain_filters(
    scene: BinScene,
    view,
    descent,
    failed: tuple[float, float] | None = None,
    *,
    wall_clearance: float | None = None,
) -> dict[str, Any]:
    """The filter chain's options of a pick (:func:`graphcloth.grasp.box_grasps.grasp_boxes`):
    the scene's margins, the last failed grasp pixel, the cart's walls (points closer than
    ``wall_clearance`` m to one are dropped; default the config's) and the pinch."""
    config = scene.config
    clearance = config.wall_clearance if wall_clearance is None else float(wall_clearance)

    def collides(xy: np.ndarray, depth: np.ndarray) -> np.ndarray:
        points = view.camera.pixel_to_world(xy[:, 0], xy[:, 1], depth)
        return scene.wall_distance(points) < clearance

    def takes_more(xy: np.ndarray, own: np.ndarray) -> np.ndarray:
        return np.isnan(descent.tips(xy, own))

    return {
        "pinch": takes_more,
        "edge_margin": config.edge_margin,
        "height_percentiles": config.height_percentiles,
        "other_margin": config.other_margin,
        "failed": [] if failed is None else [failed],
        "failed_radius": config.failed_radius,
        "obstacle": collides,
    }
