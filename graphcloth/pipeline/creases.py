"""Where the fold plan creases a garment, for the simulation's mesh: strips along the creases
of a category's folds, meshed finer than the rest (:class:`robots.cloth_mesh.FineBand`).

A fold's crease on a mesh of 4 cm edges cannot bend tighter than about one edge: it stands as
a ~5 cm arch that leans after the release and slides the flap along the layer under it (the
thirteenth pass's "spring-back", ``benchmarks/flap_release.py``). A 2 cm mesh lays it down at
4-6x the CPU; a strip of 2 cm triangles along the crease does nearly as well at a fraction.

The creases are those of :func:`planners.task.fold_plan`'s folds for the category, each the
perpendicular bisector of the part it carries (a keypoint of the garment's own shape) and the
place it carries it to: the simulated cloth is meshed for the task, as a finer mesh would be
everywhere; the plan, made from the overhead view, does not see the mesh.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from robots.checks import ArgumentValueError
from robots.cloth_mesh import FineBand

__all__ = ["CREASE_FOLDS", "crease_bands"]

#: Per category, each fold's carried keypoint and where it goes, as keypoint names whose mean
#: is the place (from the plans of tuning seeds 0-3: the sleeves go to the body's middle at
#: the armpits, the short sleeve top's hem corners there too, the long sleeve top's one hem
#: corner to its own side's chest). Not the trousers: with strips along their two creases (the
#: leg onto the other, the legs' end onto the waist) tuning seeds 0-4 placed 5/10 against 7/10
#: (spring-back 4 against 1); their misses are mostly the place moving during the carry.
CREASE_FOLDS: Mapping[str, tuple[tuple[str, tuple[str, ...]], ...]] = {
    "short-sleeve-top": (
        ("sleeve_end_left", ("armpit_left", "armpit_right")),
        ("sleeve_end_right", ("armpit_left", "armpit_right")),
        ("hem_left", ("armpit_left", "armpit_right")),
        ("hem_right", ("armpit_left", "armpit_right")),
    ),
    "long-sleeve-top": (
        ("sleeve_end_left", ("armpit_left", "armpit_right")),
        ("sleeve_end_right", ("armpit_left", "armpit_right")),
        ("hem_left", ("shoulder_left", "armpit_left", "armpit_right")),
    ),
}


def crease_bands(
    category: str,
    keypoints: Mapping[str, np.ndarray],
    *,
    half_width: float,
    edge_length: float,
) -> list[FineBand]:
    """The strips along the creases of ``category``'s folds (none for a category not in
    :data:`CREASE_FOLDS`).

    Parameters
    ----------
    category : str
    keypoints : mapping of str -> array_like (2,)
        The garment's keypoints in the frame its outline is meshed in, m.
    half_width : float
        Each strip reaches this far either side of its crease, m (> 0).
    edge_length : float
        The strips' triangle side, m (> 0).

    Returns
    -------
    list of FineBand
        One a fold: along the perpendicular bisector of the carried keypoint and its place,
        as long as the carry is (half each side of its middle).

    Raises
    ------
    ValueError
        If a keypoint the category's folds name is missing.
    """
    bands = []
    for carried, place_names in CREASE_FOLDS.get(category, ()):
        missing = [k for k in (carried, *place_names) if k not in keypoints]
        if missing:
            raise ArgumentValueError(f"{category} keypoints lack {missing} (crease bands)")
        pick = np.asarray(keypoints[carried], dtype=float)
        place = np.mean([np.asarray(keypoints[k], dtype=float) for k in place_names], axis=0)
        middle, carry = 0.5 * (pick + place), place - pick
        across = 0.5 * np.array([-carry[1], carry[0]])
        bands.append(
            FineBand(
                start=tuple(middle - across),
                end=tuple(middle + across),
                half_width=half_width,
                edge_length=edge_length,
            )  # fmt: skip
        )
    return bands
