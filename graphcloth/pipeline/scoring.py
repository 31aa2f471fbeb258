"""Scores of executed steps: fold placement error, SoftGym-style coverage.

Folding is scored as in the reference study: a step is correct when the picked node ends
within a stated radius of its place target. Here the picked node is tracked as the garment
vertex that the gripper actually held (ground truth from the simulation), so that the score
measures the whole pipeline: perception, planning, motion and the cloth's response.
"""

from __future__ import annotations

import numpy as np

from robots.checks import ArgumentValueError, as_float_array, check_number

__all__ = [
    "CAUSES",
    "DEFAULT_PLACE_RADIUS",
    "covered_area",
    "failure_cause",
    "misplacement",
    "placement_error",
]

#: Where a failed or missed step went wrong: what the camera and grounding saw, what the plan
#: asked for, how the arm moved, how the cloth behaved.
CAUSES = ("perception", "plan", "motion", "cloth")

#: A grasp that holds a vertex farther than this (horizontally, metres) from the gripper
#: closed at or beyond the garment's edge: a 3 cm mesh has a vertex within 2.1 cm of any
#: point it covers.
OFF_EDGE_OFFSET = 0.025

#: Radius (metres) within which a folded node counts as placed on its target. 3 cm is about
#: the width of Baxter's fingertip pads plus the grasp point's uncertainty from one 5x5-pixel
#: depth patch, and about a tenth of the width of the half-size garments the scenes use: a
#: node this close lies on its target's fold line, as a person would judge a fold by eye.
DEFAULT_PLACE_RADIUS = 0.03


def placement_error(vertex: np.ndarray, target: np.ndarray) -> float:
    """Horizontal distance (metres) between a tracked garment vertex and its place target.

    Height is left out: a folded part lies on top of the layer under it, a few millimetres
    above the point that the camera saw before the fold.
    """
    a, b = as_float_array(vertex, "vertex"), as_float_array(target, "target")
    if a.shape != (3,) or b.shape != (3,):
        raise ArgumentValueError(
            f"vertex and target must be 3-vectors, got {a.shape} and {b.shape}"
        )
    return float(np.hypot(*(a[:2] - b[:2])))


def covered_area(vertices: np.ndarray, *, cell: float = 0.005, radius: float = 0.01) -> float:
    """Area of the table covered by the garment, seen from above (SoftGym's coverage measure).

    As in SoftGym, the plane is cut into square cells and a cell is covered when its centre
    lies within ``radius`` of a vertex (projected on the plane); the area is the covered
    cells' total. Coverage is this area divided by that of the flat garment.

    Parameters
    ----------
    vertices : np.ndarray, shape (N, 3)
        Garment vertices, metres.
    cell : float
        Cell size, metres (> 0).
    radius : float
        Radius around each vertex, metres (> 0); about the mesh spacing, so that a flat mesh
        covers its outline without holes.

    Returns
    -------
    float
        Square metres.
    """
    points = as_float_array(vertices, "vertices")
    if points.ndim != 2 or points.shape[1] != 3 or len(points) == 0:
        raise ArgumentValueError(f"vertices must have shape (N, 3) with N >= 1, got {points.shape}")
    if not np.all(np.isfinite(points)):
        raise ArgumentValueError("vertices must be finite")
    # 0.1 mm cells: a 1 m garment is then a 10,000 x 10,000 grid
    cell = check_number(cell, "cell", minimum=1e-4)
    radius = check_number(radius, "radius", minimum=0.0, low_open=True, maximum=1.0)
    xy = points[:, :2]
    origin = xy.min(axis=0) - radius
    shape = np.ceil((xy.max(axis=0) + radius - origin) / cell).astype(int) + 1
    covered = np.zeros(shape, bool)
    reach = int(np.ceil(radius / cell))
    offsets = np.arange(-reach, reach + 1)
    dx, dy = np.meshgrid(offsets, offsets, indexing="ij")
    home = np.floor((xy - origin) / cell).astype(int)
    for ox, oy in zip(dx.ravel(), dy.ravel(), strict=True):
        cells = home + [ox, oy]
        centres = origin + (cells + 0.5) * cell
        near = np.hypot(*(centres - xy).T) <= radius
        inside = near & np.all((cells >= 0) & (cells < shape), axis=1)
        covered[cells[inside, 0], cells[inside, 1]] = True
    return float(covered.sum() * cell * cell)


def failure_cause(reason: str) -> str:
    """The :data:`CAUSES` entry of a failed step's reason (the pipeline's wording)."""
    if reason.startswith("perception") or reason.startswith("nothing grasped"):
        return "perception"  # no garment where the grounded pick point was
    if reason.startswith("motion planning"):
        return "motion"
    return "cloth"  # a grasp that slipped, a simulation that diverged


def misplacement(
    error: float,
    *,
    radius: float,
    grasp_offset: float | None,
    gripper_error: float | None,
    release_error: float | None,
    place_drift: float | None,
) -> tuple[str, str]:
    """Why a fold step that ran ended ``error`` metres from its target (> ``radius``).

    The causes are checked in the order the step meets them (all distances horizontal,
    metres; None: not measured): the grasp held a vertex far from the gripper (the pick point
    lay off the garment's edge: perception), the gripper let go off its release point
    (motion), the garment under the place moved during the carry (the place the plan saw was
    stale: cloth), the held vertex was already off the target at the release (the release
    point did not bring it there: plan); otherwise the node moved after the release (it
    sprang back or slid: cloth).

    Returns
    -------
    (str, str)
        The cause (:data:`CAUSES`) and the reason's text.
    """
    half = 0.5 * radius
    if grasp_offset is not None and grasp_offset > OFF_EDGE_OFFSET:
        return "perception", (
            f"misplaced by {error:.3f} m: the grasp held a vertex {grasp_offset:.3f} m from "
            "the gripper (the pick point lay at or off the garment's edge)"
        )
    if gripper_error is not None and gripper_error > half:
        return "motion", (
            f"misplaced by {error:.3f} m: the gripper let go {gripper_error:.3f} m from its "
            "release point"
        )
    if place_drift is not None and place_drift > half:
        return "cloth", (
            f"misplaced by {error:.3f} m: the garment under the place moved {place_drift:.3f} m "
            "during the carry"
        )
    if release_error is not None and release_error > radius:
        return "plan", (
            f"misplaced by {error:.3f} m: the held vertex was {release_error:.3f} m from the "
            "target at the release"
        )
    moved = "" if release_error is None else f" ({release_error:.3f} m at the release)"
    return "cloth", f"misplaced by {error:.3f} m: the node moved after the release{moved}"
