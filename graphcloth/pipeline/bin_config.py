"""Settings of the bin-picking episode: the cart's load, the detection, the filter chain, the
motion (the study's in-cart waypoints or the planner alone), the grasp model, the budget."""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

from graphcloth.pipeline.config import JsonConfig
from robots.checks import (
    ArgumentTypeError,
    ArgumentValueError,
    as_seed,
    check_choice,
    check_flag,
    check_image_size,
    check_integer,
    check_number,
    check_vector,
)

__all__ = ["BIN_DETECTIONS", "BIN_MOTIONS", "MAX_SEED", "REMOVED_FIELDS", "BinPickConfig"]

#: Largest cart seed (its planning seeds follow it and must stay 32-bit).
MAX_SEED = 2**31 - 1_000_000

#: Where the boxes come from: Felzenszwalb's graph segmentation of the overhead RGB image
#: (annotation-free), ``"learned"``, the pixel detector trained on rendered carts
#: (:class:`graphcloth.pipeline.bin_learned.PixelDetector`, read from
#: :attr:`BinPickConfig.detector_file`), or ``"oracle"``, the renderer's item labels (an
#: upper bound).
BIN_DETECTIONS = ("felzenszwalb", "learned", "oracle")
#: ``"waypoints"``: the study's trajectory, straight down into the cart from a waypoint above
#: the grasp and straight back up to it, OMPL between; ``"planner"``: OMPL alone from home to
#: just above the grasp and from just above it to the release, the cart's walls as obstacles.
BIN_MOTIONS = ("waypoints", "planner")
#: Fields removed after they lost their measurement (docs/results/bin-picking.md keeps the
#: figures), with the value that left them off: a saved config (a ``result.json`` of an earlier
#: pass) loads with them at that value and is refused with one set
#: (:meth:`~graphcloth.pipeline.config.JsonConfig.from_mapping`).
REMOVED_FIELDS = MappingProxyType(
    {
        "straight_speed": None, "lift_speed": None, "lift_height": None, "lift_hold_s": 0.0,
        "drag_check": False, "drag_load": None, "drag_drop": 0.02, "drag_share": 0.5,
        "min_bite": 0.0, "moving_drop": None,
    }
)  # fmt: skip


@dataclass(frozen=True)
class BinPickConfig(JsonConfig):
    """How a bin-picking episode is built and run.

    Attributes
    ----------
    items : int
        Garments in the cart (1..60): the reference pile's categories in turn (a towel, tops,
        shorts).
    scale : float
        Garment size relative to the sampled full size (> 0; 0.3 fits the cart's floor).
    edge_length : float
        Cloth mesh resolution, m (> 0; at most half the smallest item's width).
    image_size, video_size : tuple of int
        Overhead image and video frame (width, height), pixels.
    detection : str
        One of :data:`BIN_DETECTIONS`.
    motion : str
        One of :data:`BIN_MOTIONS`.
    detector_file : str or None
        The fitted pixel detector's file
        (:meth:`graphcloth.pipeline.bin_learned.PixelDetector.save`); needed by the
        ``"learned"`` detection, and only by it.
    min_box_px : int
        Detections with fewer pixels are not boxed.
    edge_margin : float
        Box-edge band dropped by the filter chain, fraction of the box's width / height.
    height_percentiles : tuple of float
        Heights kept by the filter chain, percent.
    other_margin : float
        Points within this distance of another box's item are dropped, pixels.
    failed_radius : float
        Points within this distance of the last failed grasp are dropped, pixels.
    covered_last : bool
        Boxes whose item another lies on (:func:`graphcloth.pipeline.bin_cover.covered_boxes`,
        half the layer spacing higher across their border) are tried after the free ones
        (False: topmost first alone, the study's order).
    join_pieces : bool
        When no box keeps a grasp point, choose again with boxes that meet without a height
        step taken for one garment's pieces
        (:func:`graphcloth.pipeline.bin_pieces.piece_groups`), which the ``others`` filter
        does not keep apart (False: every box is another item to every other, and the pick
        ends the episode). Only then: on tuning carts 0-7 the height alone joins 12 of 42
        touching pairs of different garments (20 of 25 pairs of one garment's pieces).
    wall_clearance : float
        Points whose world (x, y) is closer than this to a cart wall are dropped (the fingers
        and wrist would meet the wall on the way down), m.
    wall_fallback : float or None
        When no box keeps a point (after the other second choices), choose again with this
        clearance from the walls, m (> 0, below ``wall_clearance``; None: the episode
        stops): a garment lying along a wall has all its points within ``wall_clearance``,
        and the motion planner, which holds the walls as obstacles, tells which of the
        nearer points the gripper reaches (a yaw along the wall).
    layer_spacing : float
        Smallest vertical distance between the tops of two stacked cloth layers, m (> 0):
        twice the simulated cloth's radius (:attr:`robots.cloth.Fabric.radius`, layers in
        contact). The fingertips go half of it below the item's highest seen point in the
        pads' footprint (:mod:`graphcloth.pipeline.bin_pinch`), and the gripper holds every
        layer reaching above them (:func:`robots.pile_grasp.close_gripper` ``depth=None``).
    lowest_grasp : float
        The grasp frame stays at least this far above the cart's floor, m (the fingertips
        reach 1.85 cm below it). 2.1 cm: the planner's descent keeps its 2 mm clearance from
        the floor with the fingertip pads (the lowest finger geometry once the finger boxes
        are trimmed to the fingers' meshes, :func:`robots.baxter_build.trim_finger_boxes`)
        down to 2.05 cm; the fingertips 2.5 mm up, under a garment flat on the floor (mesh
        3 mm up). The URDF's finger boxes stopped the descent at 2.2 cm, so 2.4 cm before.
    above_cart : float
        The waypoints above the grasp are this far above the cart's rim, m (> 0).
    approach_height : float
        ``"planner"`` motion: the straight descent onto the grasp and lift after it, m (> 0).
    pinch_step : float or None
        The pinch takes as the item's only the part of its box that the grasp point reaches
        in the pads' footprint without crossing a height step of more than this
        (:class:`~graphcloth.pipeline.bin_pinch.PinchDescent` ``step``), m (> 0; None: the
        whole box is the item's): a box that joins two touching garments gives the pinch
        the other's cloth as the item's own, and the fingers close on both.
    release_height : float
        The grasp frame lets go this far above the drop-off mat, m (> 0).
    settle_s : float
        Longest settling after each release, simulated s (> 0).
    rest_speed : float
        Before each overhead picture the cart's cloth is simulated on (the robot still, no
        air drag, the working time step) until every vertex moved less than ``rest_speed``
        times ``rest_window_s`` over the last window, m/s (> 0;
        :meth:`~graphcloth.pipeline.bin_scene.BinScene.come_to_rest`): the first view once saw
        cloth that then fell 12-33 mm before the fingers closed.
    rest_window_s : float
        The window the rest test measures each vertex's move over, simulated s (> 0): long
        enough that a vertex jittering in contact does not count as moving.
    rest_cap_s : float
        Longest wait for rest before a picture, simulated s (>= 0; 0: no wait, the picture
        right after the fall or the settling after a release); a cart still moving then is
        pictured anyway and the pick records why (``PickOutcome.rest_note``).
    bob_step : float or None
        After a close that held nothing (the fingers closed fully), open, lower the grasp
        frame this much and close again, down to the lowest grasp
        (:func:`graphcloth.pipeline.bin_bob.bob_down`), m (> 0; None: the pick goes on
        empty): cloth pictured still moving sinks on under the pads before they close. The
        layer spacing (6 mm), a step that passes no layer; on held-out carts 117, 130 and 150 it
        held the item a first close had missed.
    timeout_s : float
        Time limit of each OMPL plan, s.
    max_picks : int or None
        Pick budget; default twice the items.
    fall_air_drag : float
        Drag rate on the cloth while the fill falls into the cart, 1/s (> 0; terminal speed
        g / fall_air_drag; :func:`robots.cart.settle_cart`): falling faster, a garment pushed
        through another now and then and the two came out of the cart together.
    seed : int
        Draws the garments and their drops into the cart; the episode's planning uses its own
        ``rng``.
    """

    removed_fields = REMOVED_FIELDS
    removed_record = "docs/results/bin-picking.md"

    items: int = 8
    scale: float = 0.3
    edge_length: float = 0.05
    image_size: tuple[int, int] = (320, 240)
    video_size: tuple[int, int] = (320, 240)
    detection: str = "felzenszwalb"
    motion: str = "waypoints"
    detector_file: str | None = None
    min_box_px: int = 60
    edge_margin: float = 0.1
    height_percentiles: tuple[float, float] = (10.0, 90.0)
    other_margin: float = 8.0
    failed_radius: float = 8.0
    covered_last: bool = True
    join_pieces: bool = False
    wall_clearance: float = 0.06
    wall_fallback: float | None = None
    # 2 x robots.cloth.Fabric().radius (3 mm; a test holds them equal), written out so that
    # the settings need not import MuJoCo
    layer_spacing: float = 0.006
    lowest_grasp: float = 0.021
    above_cart: float = 0.08
    approach_height: float = 0.06
    pinch_step: float | None = None
    release_height: float = 0.2
    settle_s: float = 1.0
    rest_speed: float = 0.002
    rest_window_s: float = 0.5
    rest_cap_s: float = 8.0
    bob_step: float | None = 0.006
    timeout_s: float = 2.0
    max_picks: int | None = None
    # robots.cart.CART_FALL_AIR_DRAG (a test holds them equal), written out as layer_spacing
    fall_air_drag: float = 24.0
    seed: int = 0

    def __post_init__(self) -> None:
        check_integer(self.items, "items", minimum=1, maximum=60)
        check_choice(self.detection, "detection", BIN_DETECTIONS)
        check_choice(self.motion, "motion", BIN_MOTIONS)
        if (self.detection == "learned") != (self.detector_file is not None):
            raise ArgumentValueError(
                "detector_file goes with the 'learned' detection and only with it, got "
                f"detection {self.detection!r} and detector_file {self.detector_file!r}"
            )
        if self.detector_file is not None and not isinstance(self.detector_file, str):
            raise ArgumentTypeError(
                f"detector_file must be a path string, got {self.detector_file!r}"
            )
        check_flag(self.covered_last, "covered_last")
        check_flag(self.join_pieces, "join_pieces")
        for name in ("bob_step", "pinch_step", "wall_fallback"):
            if getattr(self, name) is not None:
                check_number(getattr(self, name), name, minimum=0.0, low_open=True)
        if self.wall_fallback is not None and self.wall_fallback >= self.wall_clearance:
            raise ArgumentValueError(
                f"wall_fallback {self.wall_fallback} m must be below wall_clearance "
                f"{self.wall_clearance} m"
            )
        for name in (
            "scale",
            "edge_length",
            "layer_spacing",
            "above_cart",
            "approach_height",
            "release_height",
            "settle_s",
            "rest_speed",
            "rest_window_s",
            "timeout_s",
            "fall_air_drag",
        ):
            check_number(getattr(self, name), name, minimum=0.0, low_open=True)
        for name in ("lowest_grasp", "wall_clearance", "other_margin", "rest_cap_s"):
            check_number(getattr(self, name), name, minimum=0.0)
        check_number(self.failed_radius, "failed_radius", minimum=0.0)
        check_number(self.edge_margin, "edge_margin", minimum=0.0, maximum=0.5, high_open=True)
        low, high = check_vector(self.height_percentiles, "height_percentiles", length=2)
        if not 0.0 <= low < high <= 100.0:
            raise ArgumentValueError(
                f"height_percentiles must satisfy 0 <= low < high <= 100, got {low, high}"
            )
        check_integer(self.min_box_px, "min_box_px", minimum=1)
        if self.max_picks is not None:
            check_integer(self.max_picks, "max_picks", minimum=1, maximum=10_000)
        as_seed(self.seed, name="BinPickConfig.seed")
        # OMPL and MuJoCo take 32-bit seeds; the episode plans with seed + 1 and up
        check_integer(self.seed, "seed", maximum=MAX_SEED)
        for name in ("image_size", "video_size"):
            check_image_size(getattr(self, name), name, maximum=4096)

    @property
    def picks(self) -> int:
        """The pick budget: ``max_picks``, or twice the items."""
        return 2 * self.items if self.max_picks is None else self.max_picks
