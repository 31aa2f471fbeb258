"""Settings of the storage episode: the pile, the perception, the grasp model, the budget."""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from graphcloth.pipeline.config import FOLD_CARRY_ACCELERATION, FOLD_CARRY_SPEED, JsonConfig
from robots.checks import (
    ArgumentValueError,
    as_seed,
    check_choice,
    check_image_size,
    check_integer,
    check_number,
    check_vector,
)

__all__ = ["REMOVED_FIELDS", "SEGMENTATIONS", "StoreConfig"]

#: Segmentations a storage episode runs by name: skimage's Felzenszwalb graph segmentation
#: (:class:`graphcloth.segment.methods.FelzenszwalbSegmenter`) and ``"oracle"``, the
#: renderer's ground-truth labels (an upper bound, not a method). Trained networks are passed
#: to :func:`~graphcloth.pipeline.storing.run_store_episode` as ``segmenter`` objects.
SEGMENTATIONS = ("felzenszwalb", "oracle")

#: :class:`StoreConfig` fields of earlier passes that were removed, each with the value that
#: left it off (``docs/results/storage.md``, "Fifteenth pass"): a saved config that has one at
#: that value still loads, one that set it is refused (:meth:`JsonConfig.from_mapping`).
#: ``lay_down``: 1 of 3 held-out piles 621-623 on the hard baskets against the defaults' 3 of
#: 3; ``release_spots``: tied on tuning piles, never won; ``baskets_apart``: never run on piles.
REMOVED_FIELDS = MappingProxyType(
    {"lay_down": False, "release_spots": "fixed", "baskets_apart": False}
)


@dataclass(frozen=True)
class StoreConfig(JsonConfig):
    """How a storage episode is built and run.

    Attributes
    ----------
    items : int
        Items in the pile (1..7, the reference pile's first ``items``: a towel, tops, shorts).
    edge_length : float
        Cloth mesh resolution, m (> 0; 0.05 as in the pile dataset, coarser is faster).
    image_size : tuple of int
        Overhead image (width, height), pixels.
    video_size : tuple of int
        Video frame (width, height), pixels.
    segmentation : str
        One of :data:`SEGMENTATIONS` (overridden by a ``segmenter`` passed to the episode).
    strategy : str
        Grasp strategy, a key of :data:`graphcloth.grasp.STRATEGIES` (default the reference
        ``"wrinkles"``).
    fallback_strategy : str or None
        Strategy for the areas where ``strategy`` finds no grasp point (the wrinkle window
        needs a depth relief, which a single item lying flat lacks); None: none.
    graph : str
        Graph of each area the grasp point becomes a node of (``"skeleton"``, ``"contour"``
        or ``"none"``); an area whose graph cannot be built is planned with ``"none"``.
    min_area_px : int
        Areas smaller than this are not picked, pixels; once no area that size is left on the
        table nor on a basket's rim, the table's areas of a quarter of it are (what the reach
        band leaves of an item lying mostly beyond it).
    max_attempts : int or None
        Attempt budget: grasps tried (planned or not) before the episode gives up; default
        twice the number of items.
    layer_spacing : float
        Smallest vertical distance between two stacked layers' tops, m (> 0; 0.006: the
        simulated cloth's 3 mm radius on either side of two meshes in contact), the same
        gripper model as bin picking (:mod:`graphcloth.pipeline.store_pinch`): the
        fingertips go to the middle of the heights that pinch the item alone (half the
        spacing into a flat item), never lower than the lowest grasp height above the table
        allows, and the gripper holds every layer reaching above them
        (:func:`robots.pile_grasp.close_gripper` with ``depth=None``).
    grasp_yaws : tuple of (float or None)
        Gripper yaws tried in turn, per arm, until a pick-and-place is planned, rad (None: the
        yaw IK finds from the arm's pose): a straight lift can run into a joint limit from
        one IK solution and not from another.
    failed_radius : float
        A grasp point that failed is not chosen again within this distance, m (> 0).
    lift_height : float
        The held cloth rises at least this far above the pick before the transit, m (> 0).
    timing : str
        How the straight moves (descent, lift, lowering onto the basket, retreat) are timed
        (:func:`planners.motion.pick_and_place`): ``"through"`` (default) through their 1 cm
        IK waypoints at speed, the held cloth's grasp point within ``carry_speed`` and
        ``carry_acceleration``; ``"stop"``: at rest at each waypoint (about 5 s more robot
        time per grasp: single grasps took 15.4-16.5 s, goal 15 s; only with
        ``carry="fixed"``).
    carry_speed, carry_acceleration : float
        With ``timing="through"``, the held cloth's grasp point moves at most this fast,
        m/s, and changes speed at most this fast, m/s^2, on the lift and the lowering (the
        fold's carry limits, :data:`graphcloth.pipeline.config.FOLD_CARRY_SPEED`).
    carry : str
        ``"hanging"`` (default): the grasp frame carries the cloth ``carry_clearance`` plus
        its hanging length over the rim and lowers it into the basket until that length meets
        the contents seen under the release point, the length estimated from the overhead
        depth image (:mod:`graphcloth.pipeline.store_carry`); ``"fixed"``: ``lift_height``
        over the pick and released ``release_height`` over the rim (the hanging cloth
        dragged over the basket's inner wall and stayed there, held-out piles 542-553).
    carry_clearance : float
        With ``carry="hanging"``: the estimated lowest point of the held cloth stays this far
        over the rim on the transit, m (>= 0).
    release_clearance : float
        With ``carry="hanging"``: the grasp frame lets go at least this far above the
        contents' top, m (>= 0; the fingertips reach ``pad_length / 2`` = 1.85 cm below it).
    highest_carry : float
        With ``carry="hanging"``: the transit's grasp frame at most this far over the table
        top, m (> 0; the arms reach top-down over the baskets and the pile to 0.6 m).
    release_height : float
        With ``carry="fixed"``: the grasp frame lets go this far above the basket's rim, m
        (> 0).
    release_offset : tuple of float
        Where over the basket the grasp frame lets go, from the basket's centre, m, each at
        most 0.1 m (the baskets are 0.3 m wide,
        :data:`~graphcloth.pipeline.workcell.STORAGE_BASKET_SIZE`): along world x (negative:
        towards the back wall, on Baxter's side) and along y away from the pile (towards the
        basket's outer wall). Cloth let go from 0.15 m over the centre came to hang over the
        front wall (+x) in held-out trials. No outward shift by default: 3 cm outwards left
        items over the back wall by the outer corner (held-out pile 528), beyond what the
        overhead camera sees at rim height (|y| <= 0.64 m).
    release_sweep : tuple of float
        With ``carry="hanging"``: how far the grasp frame moves sideways while it lowers the
        cloth into the basket, m, along world x and along y away from the pile, as
        ``release_offset``: the transit ends over the release point less this, the lowering
        goes straight down until the hanging length meets the contents, then on along a line
        to ``release_clearance`` over them at the release point, laying the hanging part
        along the way (:func:`~graphcloth.pipeline.store_carry.store_pick_place`); both ends
        within 0.1 m of the basket's centre per axis. ``(0, 0)`` (default): straight down,
        released where the hanging length meets the contents.
    reach_x : tuple of float or None
        Band of world x where grasp points are chosen, m: the cloth seen beyond it is left out
        of the areas (the arms reach top-down to the table for x 0.45-0.80 m,
        :data:`graphcloth.pipeline.workcell.STORAGE_PILE_CENTER`); None: anywhere.
    reach_behind : float or None
        With ``reach_x``: the table behind each basket (between its back wall and Baxter,
        within its y range) is grasped from too, from this world x on, m (the arm on that side
        reaches down to x 0.38 m there at y -0.57 to -0.65 m, at one or more of the three
        yaws; in front of Baxter, x 0.45 m); None (default): the band applies there too.
        Cloth that slid over a back wall after its release lay there, seen but left out of
        the band (tuning pile 1000, README).
    rim_band : float
        Where the table holds no cloth area any more, the cloth seen above a basket's rim
        within this distance inside its walls is grasped again and let go of over the basket
        (:meth:`~graphcloth.pipeline.store_scene.StoreScene.on_rim`), m (> 0); areas there
        need a quarter of ``min_area_px``. An area seen there also counts with its part
        inside the basket, at least ``basket_margin`` from the walls
        (:meth:`~graphcloth.pipeline.store_scene.StoreScene.in_basket`): an item hanging over
        a wall shows only about a centimetre of it on the wall's top; so does the cloth inside
        along a wall that cloth is seen hanging down the outside of
        (:meth:`~graphcloth.pipeline.store_scene.StoreScene.over_wall`).
    regrasp_inside : bool
        Where no area is left on the table nor on a rim and the episode goes on (an item is
        not yet in a basket), grasp the cloth seen inside a basket (away from its walls,
        :meth:`~graphcloth.pipeline.store_scene.StoreScene.in_basket`; areas of a quarter of
        ``min_area_px``) and let it go over the basket again (default False): items ended
        over the outer walls, beyond the camera's view, with their part inside seen and
        nothing on a rim (tuning pile 1000 with ``release_sweep``, README).
    rim_parts : bool
        Once the table is clear and the segmentation's areas give no rim grasp, the cloth
        seen in a basket within 10 cm of its walls that the segmentation gives no area is
        split into its connected parts, and those seen on a rim are grasped again like the
        segmentation's (default False; ``GraspOutcome.rim_part``): Felzenszwalb's table
        removal drops every segment touching the image's border, which the baskets' contents
        do, so an item left over a wall had no area there
        (:meth:`~graphcloth.pipeline.store_scene.StoreScene.near_walls`). Fresh held-out
        piles 630-632 and 640-643: 3 of 7 stored against 2 of 7 with it off, 41/49 items
        against 40/49, one pile an item worse (sixteenth pass); its grasps hold stored cloth,
        and what it gains or loses comes from moving that cloth, not from finding the item
        left out.
    wall_view : bool
        Where the pile's camera proposes nothing more (table, rims, the table's small areas)
        and the episode goes on, look from over each basket
        (:meth:`~graphcloth.pipeline.store_scene.StoreScene.wall_view`, the overhead camera
        moved there, as a robot would turn its camera) for cloth over its walls' tops or
        hanging outside them, and grasp that cloth's part inside the basket
        (:meth:`~graphcloth.pipeline.store_scene.StoreScene.wall_parts`; default False;
        ``GraspOutcome.wall_view``): 15 of the 19 items the defaults left out on held-out
        piles 613-643 ended over a wall, 21-79 % inside, with nothing proposed. Fresh
        held-out piles 650-652: 2 of 3 stored as with it off, 20/21 items against 19/21
        (651: it stored an item hanging over the outer wall, beyond the pile's camera);
        seventeenth pass.
    wall_repair : bool
        Where the pile's camera proposes nothing more (as ``wall_view``, tried before it) and
        the episode goes on, look from over each basket, segment that view and grasp a
        segment seen over a wall and inside the basket or on the table beside it (an item
        left hanging over the wall: :func:`~graphcloth.pipeline.store_repair.crossing_items`)
        on its part outside the basket first, then inside
        (:func:`~graphcloth.pipeline.store_repair.repair_parts`); the carry rises by the
        basket's height more than the hang seen (the part hanging down the wall's outer face
        is hidden from above) and lets go over the basket's middle (default True;
        ``GraspOutcome.repair_part``): every failed held-out trial of 660-677 stopped with
        items hanging over walls and nothing proposed. Fresh held-out piles 682, 684, 685:
        2 of 3 stored, 20/21 items, against 1 of 3, 17/21 with it off (684 4/7 -> 7/7; the
        trials are the same until the defaults stop); twentieth pass.
    hang_view : bool
        With ``carry="hanging"`` and no ``release_sweep``: the carry stops over the basket,
        a depth camera in front of the held cloth
        (:meth:`~graphcloth.pipeline.store_scene.StoreScene.hang_view`) sees how far it
        hangs under the fingers, and the lowering takes its lower end to 2 cm over the
        contents before the fingers open (:mod:`graphcloth.pipeline.store_hang`; default
        False; ``GraspOutcome.carry["seen_hang"]``): the estimate from a segmented area
        spanning several items ran to 0.4-0.8 m against 0.16-0.31 m hung, the release was
        capped at the arms' highest, and 4 of the 7 such releases on held-out piles 630-652
        left their item over a wall. Fresh held-out piles 660-663: 2 of 4 stored against 1 of 4
        with it off, 25/28 items against 23/28, one pile stored with it off not with it
        (eighteenth pass).
    hang_lift : bool
        With ``hang_view``: the arm stops right after the straight lift and the hang view
        looks at the held cloth over the pick; the carry's height (and the release planned
        under it) is set from the hang seen there rather than the estimate, the rest of the
        carry planned from the lift's end (:func:`~graphcloth.pipeline.store_hang.lift_carry_z`,
        :func:`~graphcloth.pipeline.store_carry.carry_from_lift`; default False;
        ``GraspOutcome.carry["lift_hang"]``): held-out pile 661's item, estimated to hang
        0.19 m from the pile's image, hung 0.34 m and was dragged over the pile-side wall on
        the way in (eighteenth pass). Where the cloth still lies on the pile at the lift's
        end, it hangs farther than seen: the carry goes to the arms' highest.
    hang_wait_s : float
        With ``hang_view``: the longest wait, simulated s, in [0, 2], at each look of the hang
        view (over the basket; with ``hang_lift`` over the pick too) while the held cloth
        seen still moves: looked at again every 0.1 s with the arm held still until its lowest
        point and centre moved less than 1 cm (:func:`~graphcloth.pipeline.store_hang.still`),
        so that the lowering starts with the cloth near the vertical (default 0: one look):
        after a wide transit tuning pile 641's item hung 17-21 cm off the vertical and was
        laid swung (eighteenth pass).
    hang_centre : bool
        With ``hang_view``: over the basket the grasp frame first moves level (at most 8 cm)
        to bring the centre of the held cloth seen under the release point, then lowers
        (:func:`~graphcloth.pipeline.store_hang.centring_shift`; default False;
        ``GraspOutcome.carry["centre_shift"]``): tuning pile 641's item hung with its centre
        8 cm behind the fingers through the whole lowering and was laid over the wall on
        Baxter's side (nineteenth pass).
    basket_margin : float
        Grasp points inside a basket keep this far from its walls' outer faces, m (> 0;
        0.05: the open fingers reach 37 mm from the grasp point across, and the wall is 1 cm).
    stored_share : float
        An item is stored when this share of its vertices lies inside the basket, in (0, 1].
    settle_s : float
        Longest settling after each release, simulated s (> 0).
    rest_speed : float
        Before every overhead picture the pile is simulated on (the arms parked, no air
        drag, the working time step) until every vertex moved less than ``rest_speed`` times
        ``rest_window_s`` over the last window, m/s (> 0;
        :meth:`~graphcloth.pipeline.store_scene.StoreScene.come_to_rest`,
        :func:`robots.rest.come_to_rest`): a pile pictured right after its settling sank
        5-20 mm under the first grasp point before the fingers closed.
    rest_window_s : float
        The window of that test, simulated s, in [0.05, 5].
    rest_cap_s : float
        Longest wait for rest before a picture, simulated s, in [0, 60] (0: no wait); a pile
        still moving then is pictured anyway and the grasp records it (``GraspOutcome.rest``).
    timeout_s : float
        Time limit of each OMPL transit, s.
    seed : int
        Draws the pile (items, looks, drops) and seeds the motion planning.
    """

    removed_fields = REMOVED_FIELDS
    removed_record = "docs/results/storage.md"

    items: int = 7
    edge_length: float = 0.05
    image_size: tuple[int, int] = (320, 240)
    video_size: tuple[int, int] = (320, 240)
    segmentation: str = "felzenszwalb"
    strategy: str = "wrinkles"
    fallback_strategy: str | None = "chamfer"
    graph: str = "skeleton"
    min_area_px: int = 80
    max_attempts: int | None = None
    layer_spacing: float = 0.006
    grasp_yaws: tuple[float | None, ...] = (None, 0.0, 1.5707963267948966)
    failed_radius: float = 0.04
    lift_height: float = 0.25
    timing: str = "through"
    carry_speed: float = FOLD_CARRY_SPEED
    carry_acceleration: float = FOLD_CARRY_ACCELERATION
    carry: str = "hanging"
    carry_clearance: float = 0.06
    release_clearance: float = 0.04
    highest_carry: float = 0.58
    release_height: float = 0.06
    release_offset: tuple[float, float] = (-0.04, 0.0)
    release_sweep: tuple[float, float] = (0.0, 0.0)
    reach_x: tuple[float, float] | None = (0.45, 0.78)
    reach_behind: float | None = None
    rim_band: float = 0.04
    regrasp_inside: bool = False
    rim_parts: bool = False
    wall_view: bool = False
    wall_repair: bool = True
    hang_view: bool = False
    hang_lift: bool = False
    hang_wait_s: float = 0.0
    hang_centre: bool = False
    basket_margin: float = 0.05
    stored_share: float = 0.8
    settle_s: float = 1.5
    rest_speed: float = 0.002
    rest_window_s: float = 0.5
    rest_cap_s: float = 8.0
    timeout_s: float = 2.0
    seed: int = 0

    def __post_init__(self) -> None:
        check_integer(self.items, "items", minimum=1, maximum=7)
        if not isinstance(self.segmentation, str) or self.segmentation not in SEGMENTATIONS:
            raise ArgumentValueError(
                f"segmentation must be one of {SEGMENTATIONS}, got {self.segmentation!r}"
            )
        from graphcloth.grasp import STRATEGIES

        check_choice(self.strategy, "strategy", tuple(STRATEGIES))
        check_choice(self.fallback_strategy, "fallback_strategy", (*STRATEGIES, None))
        check_choice(self.graph, "graph", ("skeleton", "contour", "none"))
        from planners.motion.carries import TIMINGS

        check_choice(self.timing, "timing", TIMINGS)
        check_choice(self.carry, "carry", ("hanging", "fixed"))
        if self.carry == "hanging" and self.timing != "through":
            raise ArgumentValueError(
                f"the hanging carry times its straight moves through their waypoints; "
                f"timing={self.timing!r} needs carry='fixed'"
            )
        check_number(self.carry_clearance, "carry_clearance", minimum=0.0)
        check_number(self.release_clearance, "release_clearance", minimum=0.0)
        for flag in (
            "regrasp_inside",
            "rim_parts",
            "wall_view",
            "wall_repair",
            "hang_view",
            "hang_lift",
            "hang_centre",
        ):
            if not isinstance(getattr(self, flag), bool):
                raise ArgumentValueError(f"{flag} must be a bool, got {getattr(self, flag)!r}")
        for name in (
            "edge_length",
            "layer_spacing",
            "lift_height",
            "carry_speed",
            "carry_acceleration",
            "release_height",
            "highest_carry",
            "settle_s",
            "failed_radius",
            "rim_band",
            "basket_margin",
            "rest_speed",
        ):
            check_number(getattr(self, name), name, minimum=0.0, low_open=True)
        check_number(self.rest_window_s, "rest_window_s", minimum=0.05, maximum=5.0)
        check_number(self.rest_cap_s, "rest_cap_s", minimum=0.0, maximum=60.0)
        check_number(self.stored_share, "stored_share", minimum=0.0, maximum=1.0, low_open=True)
        if not isinstance(self.grasp_yaws, tuple | list) or not self.grasp_yaws:
            raise ArgumentValueError(
                f"grasp_yaws must be a non-empty tuple, got {self.grasp_yaws!r}"
            )
        for yaw in self.grasp_yaws:
            if yaw is not None:
                check_number(yaw, "grasp_yaws[i]", minimum=-np.pi, maximum=np.pi)
        offset = check_vector(self.release_offset, "release_offset", length=2)
        if np.abs(offset).max() > 0.1:
            raise ArgumentValueError(f"release_offset must be within 0.1 m, got {offset.tolist()}")
        sweep = check_vector(self.release_sweep, "release_sweep", length=2)
        if np.abs(offset - sweep).max() > 0.1:
            raise ArgumentValueError(
                f"release_sweep {sweep.tolist()} starts {(offset - sweep).tolist()} m from the "
                "basket's centre; each axis must be within 0.1 m"
            )
        if np.any(sweep) and self.carry != "hanging":
            raise ArgumentValueError("release_sweep needs carry='hanging'")
        if self.hang_view and (self.carry != "hanging" or np.any(sweep)):
            raise ArgumentValueError(
                "hang_view sets a straight lowering of the hanging carry: it needs "
                "carry='hanging' and no release_sweep"
            )
        check_number(self.hang_wait_s, "hang_wait_s", minimum=0.0, maximum=2.0)
        if (self.hang_lift or self.hang_centre or self.hang_wait_s > 0.0) and not self.hang_view:
            raise ArgumentValueError(
                "hang_lift, hang_centre and hang_wait_s look with the hang view: they need "
                "hang_view=True"
            )
        if self.reach_x is not None:
            low, high = check_vector(self.reach_x, "reach_x", length=2)
            if not low < high:
                raise ArgumentValueError(f"reach_x must be increasing, got {self.reach_x}")
        if self.reach_behind is not None:
            check_number(self.reach_behind, "reach_behind", minimum=0.0, maximum=1.0)
            if self.reach_x is None:
                raise ArgumentValueError("reach_behind needs a reach_x band")
        if self.max_attempts is not None:
            check_integer(self.max_attempts, "max_attempts", minimum=1, maximum=10_000)
        check_integer(self.min_area_px, "min_area_px", minimum=1)
        as_seed(self.seed, name="StoreConfig.seed")
        for name in ("image_size", "video_size"):
            check_image_size(getattr(self, name), name)

    @property
    def attempts(self) -> int:
        """The attempt budget: ``max_attempts``, or twice the items."""
        return 2 * self.items if self.max_attempts is None else self.max_attempts
