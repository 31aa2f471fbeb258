"""What a bin-picking episode records: each pick's outcome, the episode's scores beside the
study's, and the recorder that writes views, box overlays, plans, motions, result and video."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from graphcloth.pipeline.results import EpisodeResult
from graphcloth.pipeline.store_results import StoreRecorder

__all__ = ["STUDY", "BinPickRecorder", "BinPickResult", "PickOutcome"]

#: The reference system (real robot, a cart of a sorting line): 650 items over 10 stress
#: trials, 7 double grasps, 99 % success, 13 s per pick.
STUDY = {
    "items": 650,
    "trials": 10,
    "double_grasps": 7,
    "success_pct": 99.0,
    "seconds_per_pick": 13.0,
}


@dataclass
class PickOutcome:
    """One pick.

    Attributes
    ----------
    pick : int
        From 0.
    boxes : int
        Boxes detected in the view.
    covered : list of int
        Boxes another item lies on (:func:`graphcloth.pipeline.bin_cover.covered_boxes`),
        tried after the others.
    pieces : list of int or None
        With ``BinPickConfig.join_pieces``, when no box kept a point at first: each box's
        group, boxes of one group taken for one garment's pieces in the second choice
        (:func:`graphcloth.pipeline.bin_pieces.piece_groups`; None: no second choice).
    unparted : bool
        With ``BinPickConfig.pinch_step``: no box kept a point with the pinch parting the
        boxes at height steps, and the point was chosen without the parts.
    near_wall : bool
        With ``BinPickConfig.wall_fallback``: no box kept a point at the walls' clearance,
        and the point was chosen at the fallback's.
    box : list of int or None
        (x0, y0, x1, y1) of the box grasped, pixels.
    skipped : list of str
        Boxes tried before it and why each was passed over (a filter emptied it, or its
        motion could not be planned).
    pick_xy : tuple of float or None
        Grasp pixel (column, row).
    grasp_m : list of float or None
        World position of the grasp frame at the grasp, m.
    intended_item : int or None
        Item seen at the grasp pixel (0-based; None: no item there).
    held_items : list of int
        Items between the fingers when they closed.
    removed_items : list of int
        Items that left the cart during the pick.
    delivered_items : list of int
        Items that ended on the drop-off mat during the pick.
    success, double, empty : bool
        Exactly one item left the cart; more than one was held; nothing was held.
    reason : str or None
        Why the pick failed (nothing to grasp, planning, empty or double grasp, dropped).
    rest : dict or None
        How the cloth came to rest before this pick's picture
        (:meth:`robots.rest.Rest.to_json`: seconds, speed m/s, test, at_rest).
    rest_note : str or None
        Why the picture saw moving cloth (the rest cap was hit); None when at rest.
    bobs : int
        With ``BinPickConfig.bob_step``, after a first close on nothing: the closes after it
        (:func:`graphcloth.pipeline.bin_bob.bob_down`).
    bob_depth_m : float or None
        How far below the first close the last one was, m (None: no bobbing).
    closed_frame_m : list of float or None
        Where the grasp frame was as the fingers closed (the simulator's), world m: beside
        ``grasp_m``, the arm's tracking error.
    planning_s, wall_time_s, robot_time_s : float
        OMPL planning, the whole pick (perception to settling), and the simulated robot time
        of the cycle (home -> grasp -> release -> home), s.
    """

    pick: int
    boxes: int = 0
    covered: list[int] = field(default_factory=list)
    pieces: list[int] | None = None
    unparted: bool = False
    near_wall: bool = False
    box: list[int] | None = None
    skipped: list[str] = field(default_factory=list)
    pick_xy: tuple[float, float] | None = None
    grasp_m: list[float] | None = None
    intended_item: int | None = None
    held_items: list[int] = field(default_factory=list)
    removed_items: list[int] = field(default_factory=list)
    delivered_items: list[int] = field(default_factory=list)
    success: bool = False
    double: bool = False
    empty: bool = False
    reason: str | None = None
    rest: dict[str, Any] | None = None
    rest_note: str | None = None
    bobs: int = 0
    bob_depth_m: float | None = None
    closed_frame_m: list[float] | None = None
    planning_s: float = 0.0
    wall_time_s: float = 0.0
    robot_time_s: float = 0.0

    def to_json(self) -> dict[str, Any]:
        document = dict(self.__dict__)
        if self.pick_xy is not None:
            document["pick_xy"] = [float(c) for c in self.pick_xy]
        for name in ("held_items", "removed_items", "delivered_items"):
            document[name] = [int(k) for k in document[name]]
        return document


@dataclass
class BinPickResult:
    """A bin-picking episode: its picks and the runner's record.

    Attributes
    ----------
    items : int
        Items in the cart at the start.
    items_left : int
        Items still in the cart at the end.
    picks : list of PickOutcome
        Every pick tried (a pick whose motion could not be planned is not executed; it counts
        as tried and failed).
    episode : EpisodeResult
        ``kind="bin-pick"``: one step per pick, wall time, stop reason, provenance.
    settled_s : float
        Simulated seconds the garments took to settle in the cart: their fall (until every
        vertex is slower than 5 cm/s, with air drag) and the wait until the cloth is at rest
        before the first picture.
    """

    items: int
    items_left: int = 0
    picks: list[PickOutcome] = field(default_factory=list)
    episode: EpisodeResult = field(default_factory=lambda: EpisodeResult("bin-pick", None))
    settled_s: float = 0.0

    def scores(self) -> dict[str, Any]:
        """Picks, successes, double and empty grasps, seconds per pick; the study's beside."""
        executed = [p for p in self.picks if p.robot_time_s > 0]

        def mean(values) -> float | None:
            values = list(values)
            return round(float(np.mean(values)), 3) if values else None

        successes = sum(p.success for p in self.picks)
        return {
            "picks": len(self.picks),
            "executed": len(executed),
            "successes": successes,
            "success_pct": round(100.0 * successes / len(self.picks), 1) if self.picks else None,
            "double_grasps": sum(p.double for p in self.picks),
            "empty_grasps": sum(p.empty for p in self.picks),
            "dragged": sum(len(p.held_items) == 1 and len(p.removed_items) > 1 for p in self.picks),
            "items_removed": self.items - self.items_left,
            "sim_s_per_pick": mean(p.robot_time_s for p in executed),
            "wall_s_per_pick": mean(p.wall_time_s for p in self.picks),
            "views_moving": sum(p.rest_note is not None for p in self.picks),
            "bobbed": sum(p.bobs > 0 for p in self.picks),
            "pieces_choices": sum(p.pieces is not None for p in self.picks),
            "unparted_choices": sum(p.unparted for p in self.picks),
            "near_wall_choices": sum(p.near_wall for p in self.picks),
            "study": STUDY,
        }

    def to_json(self) -> dict[str, Any]:
        episode = self.episode.to_json()
        return {
            "items": self.items,
            "items_left": self.items_left,
            "scores": self.scores(),
            "picks": [p.to_json() for p in self.picks],
            "settled_s": self.settled_s,
            "wall_time_s": self.episode.wall_time_s,
            "stopped": self.episode.stopped,
            "unstable": self.episode.unstable,
            "provenance": episode["provenance"],
        }

    def save(self, path: str | Path) -> None:
        """Write :meth:`to_json` to ``path``."""
        import json

        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(json.dumps(self.to_json(), indent=1))


class BinPickRecorder(StoreRecorder):
    """The storage recorder (per pick ``k``: ``view_k_rgb.png``, ``view_k_areas.png``,
    ``view_k_plan.png``, ``plan_k.json``; ``result.json``, ``episode.mp4``) plus the boxes
    drawn (``view_k_boxes.png``) and each pick's motion (``motion_k.json``: waypoints and
    joint trajectories)."""

    def boxes(self, pick: int, image: np.ndarray) -> None:
        """Write the box overlay of pick ``pick``."""
        from graphcloth.io import write_image

        write_image(image, self.out / f"view_{pick}_boxes.png")

    def motion(self, pick: int, document: dict[str, Any]) -> None:
        """Write the motion of pick ``pick`` (:meth:`PickMotion.to_json`)."""
        import json

        (self.out / f"motion_{pick}.json").write_text(json.dumps(document))
