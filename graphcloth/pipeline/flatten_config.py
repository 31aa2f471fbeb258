"""The tuned values of a flatten episode: :class:`FlattenConfig`, loadable from a TOML or
JSON file like every episode config (:func:`graphcloth.pipeline.config.load_config`).

Each field's default is documented once, in the class's docstring; the measurements that
chose them are in the README's "Simulated folding and flattening".
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from types import MappingProxyType
from typing import Any

from graphcloth.garments.categories import CATEGORIES
from graphcloth.pipeline.config import (
    ConfigError,
    JsonConfig,
    StepOptions,
    check_common_fields,
    check_flags,
    check_non_negative,
    check_positive,
    drop_removed_fields,
)
from planners.motion.carries import Carry
from planners.task import MATCHES

__all__ = ["FlattenConfig"]

#: The same for a flattening drag (:attr:`FlattenConfig.carry_speed`).
FLATTEN_CARRY_SPEED = 0.1
FLATTEN_CARRY_ACCELERATION = 0.5
#: The risk of a flatten step, pixels of ``e`` (:attr:`FlattenConfig.step_risk_px`): on the
#: tuning seeds 0-4 (displaced, 2 steps, ``benchmarks/flatten_risk.py``), the steps the contour
#: model predicted to gain less than this gained nothing on average and most of them raised
#: ``e``. With ``gain_model="mask"`` the tuning seeds 0-9 put it at 1.0 px (README "Simulated
#: folding and flattening").
FLATTEN_STEP_RISK_PX = 1.5
#: How a flatten step's gain is predicted (:attr:`FlattenConfig.gain_model`).
GAIN_MODELS = ("mask", "contour")
#: The share of a pull's carry by which the gate's contour model slides the whole garment, by
#: category (:attr:`FlattenConfig.gain_slide`): on the tuning seeds 0-19 the far part of a
#: short sleeve top moved a median 0.83 of the held vertex's move, and the share 0.5 raised its
#: tuning mean 0.402 -> 0.499 (held out 240-259: 0.258 -> 0.387, 260-271: 0.444 -> 0.491); the
#: trousers (0.37) and the long sleeve top (0.33) hardly slide, and the share lowered both.
FLATTEN_GAIN_SLIDE = MappingProxyType({"short-sleeve-top": 0.5})
#: The geodesic distance through the cloth, pixels of the 640x480 overhead view (about 0.13 m
#: on the table), at which a pull's drag falls to nothing (:attr:`FlattenConfig.drag_radius_px`).
FLATTEN_DRAG_RADIUS_PX = 60.0
#: The fields set otherwise for a garment category by default (:attr:`FlattenConfig.by_category`):
#: the trousers stop once a view is flat within 15 px (every view, not only the first). Chosen
#: on the tuning seeds 0-19 (trousers 0.188 -> 0.206; the short sleeve top unchanged up to
#: 16 px); fresh held out, displaced, 4 steps: trousers 312-331 0.099 -> 0.120 (ending worse
#: 5 -> 4), 332-351 0.096 -> 0.111 (5 -> 3); the short sleeve top lost with it (312-331 0.480
#: -> 0.451). A nearly flat pair of trousers has no slack for a pull to take up: it slides
#: whole, or a leg folds. And the trousers pick each flap's most displaced node
#: (``flap_peak``): tuning 0.206 -> 0.226, fresh held out 372-391 0.193 -> 0.273 (ending worse
#: 3 -> 2); a folded-up hem's corner pulled alone folds it along a diagonal. The short sleeve
#: top plans a view again with no part blocked where the gate refuses every pull
#: (``replan_refused``): tuning 0.499 -> 0.511, fresh held out 392-411 0.404 -> 0.405, one seed
#: changed in each, both gains; at its gate stops most of ``e`` lies on the parts earlier pulls
#: moved (README "Simulated folding and flattening").
FLATTEN_BY_CATEGORY = MappingProxyType(
    {
        "trousers": MappingProxyType(
            {"flat_error_px": 15.0, "stop_when_flat": True, "flap_peak": True}
        ),
        "short-sleeve-top": MappingProxyType({"replan_refused": True}),
    }
)
#: Fields of earlier passes that were removed once they lost their held-out measurement, each
#: with the value that left it off (README "Simulated folding and flattening"): a saved config
#: (a run's ``result.json`` or trial record) that has one at that value still loads, one that
#: set it is refused (:meth:`FlattenConfig.from_mapping`).
REMOVED_FIELDS = MappingProxyType(
    {
        "outward_cos": None,
        "leg_pull_px": None,
        "unfold_leg_px": None,
        "unfold_leg_error_px": 20.0,
        "pin_behind_m": None,
        "slide_turn": False,
        "peak_width": None,
        "replan_unstarted": False,
    }
)


def _shares(slide: object) -> list[object]:
    return list(slide.values()) if isinstance(slide, dict) else [slide]


def _check_table(name: str, value: object, low: float, high: float) -> None:
    """A field that is a number in [low, high], or a table of known categories to such."""
    if isinstance(value, dict):
        unknown = sorted(str(category) for category in value if category not in CATEGORIES)
        if unknown:
            raise ConfigError(
                f"FlattenConfig.{name} names unknown garment categories {unknown}; "
                f"expected some of {list(CATEGORIES)}"
            )
    for share in _shares(value):
        if (
            isinstance(share, bool)
            or not isinstance(share, int | float)
            or not low <= share <= high
        ):
            raise ConfigError(
                f"FlattenConfig.{name} must be a number in [{low:g}, {high:g}] or a table of "
                f"garment categories to such numbers, got {value!r}"
            )


def _check_by_category(config: FlattenConfig) -> None:
    """:attr:`FlattenConfig.by_category`: known categories to fields, each valid there."""
    table = config.by_category
    if not isinstance(table, dict) or not all(isinstance(v, dict) for v in table.values()):
        raise ConfigError(
            f"FlattenConfig.by_category must be a table of garment categories to tables of "
            f"fields, got {table!r}"
        )
    unknown = sorted(str(category) for category in table if category not in CATEGORIES)
    if unknown:
        raise ConfigError(
            f"FlattenConfig.by_category names unknown garment categories {unknown}; expected "
            f"some of {list(CATEGORIES)}"
        )
    names = {f.name for f in fields(config)} - {"by_category"}
    for category, changed in table.items():
        odd = sorted(str(name) for name in changed if name not in names)
        if odd:
            raise ConfigError(
                f"FlattenConfig.by_category[{category!r}] names no FlattenConfig field: {odd}"
            )
        # the fields' own checks, as the category's episode will run them
        config.for_category(category)


def _by_category_without_removed(values: object) -> object:
    """``values`` with each ``by_category`` table's :data:`REMOVED_FIELDS` left out at their
    off value (the top level is :meth:`JsonConfig.from_mapping`'s); one set otherwise raises
    :class:`ConfigError`."""
    if not isinstance(values, dict):
        return values  # refused with the field checks' own message
    kept = dict(values)
    table = kept.get("by_category")
    if isinstance(table, dict):
        kept["by_category"] = {
            category: drop_removed_fields(
                changed, REMOVED_FIELDS, f"FlattenConfig.by_category[{category!r}]"
            )
            if isinstance(changed, dict)
            else changed
            for category, changed in table.items()
        }
    return kept


@dataclass(frozen=True)
class FlattenConfig(JsonConfig):
    """How a flatten episode perceives, plans, carries and stops (:func:`run_flatten_episode`).

    Attributes
    ----------
    max_steps : int
        At most this many pick-and-place steps (default 4).
    n_nodes : int
        Nodes of both contour graphs (default 64).
    reperceive : bool
        True (default): look and plan one step at a time (each step moves the currently worst
        node). False: plan ``max_steps`` steps from the first view and execute them in order.
    candidates : int
        With ``reperceive``, each view plans this many ranked picks (default 3,
        :func:`planners.task.flatten_plan`); when a pick fails before the arm moves (its
        points cannot be grounded, or its carry or way home is blocked) the next one is tried
        in the same step, and the step fails only when all of them do. Each view leaves out
        the parts whose target an earlier step placed.
    neighbour_steps : int
        Before the next candidate, the nodes this many ring steps either side of a failed pick
        are tried, each pulled to its own matched target (default 3): the same part, held
        elsewhere.
    match : str
        How plans match current contour nodes to target nodes
        (:func:`planners.task.match_nodes`): ``"warp"`` (default), the order-keeping warp that
        leaves nodes which only drifted along the outline in place, or ``"shift"``, the
        error's best cyclic shift.
    stop_when_worse : bool
        End the episode after a step that raised the error ``e`` by more than
        ``worse_tolerance`` (default True): a pull that slid the garment or bunched it again
        is not followed by pulls planned on the worse state.
    worse_tolerance : float
        Share of ``e`` before a step (>= 0) that the step may add without ending the episode
        (default 0.1: a step that slid the garment a little often leaves a part that the next
        one spreads); 0: any raise ends it.
    flat_error_px : float
        A garment whose error ``e`` is at most this (pixels, >= 0) in the first view is left
        alone: it is flat within what a pull can improve (default 10; a trousers episode that
        started at 9.7 px more than doubled it in its first step; the trousers' 15 px,
        :attr:`by_category`).
    stop_when_flat : bool
        Apply the ``flat_error_px`` test to every view, not only the first: the episode stops
        once a step has left the garment that flat (default False; the trousers' True,
        :attr:`by_category`).
    step_risk_px : float or None
        A step is taken only when it is predicted (``gain_model``) to lower ``e`` by at least
        this (pixels, > 0); when no candidate pull is, the episode stops and says so. None:
        every planned step is taken.
    gain_model : str
        How a step's gain is predicted
        (:func:`~graphcloth.pipeline.flattening.predicted_step_error`): ``"contour"``
        (default), the contour nodes moved (:func:`planners.task.predicted_flatten_error`), or
        ``"mask"``, the overhead mask moved by the pull, its drag falling off through the cloth
        (:func:`~graphcloth.pipeline.flatten_pull.predicted_pull_error`). The mask model tells
        helpful pulls from harmful ones better on the tuning seeds, but with it the held-out
        seeds 120-139 did not score better (README "Simulated folding and flattening").
    gain_slide : float or dict of str to float
        With ``gain_model="contour"``: the share of the carry (in [0, 1]) by which the model
        moves the whole contour, the garment sliding over the table as a whole under the pull
        (:func:`planners.task.predicted_flatten_error`'s ``slide``): one share for every
        garment, or a share per garment category (:data:`graphcloth.garments.CATEGORIES`;
        a category not named: 0, only the dragged part moves; :meth:`slide_for`). Default
        ``{"short-sleeve-top": 0.5}`` (:data:`FLATTEN_GAIN_SLIDE`). The ``"mask"`` model
        does not read it (its drag already falls off through the cloth).
    flap_peak : bool
        Each planned pick is the node of its flap whose own error is largest
        (:func:`planners.task.flatten_plan`'s ``flap_peak``): the most displaced node of a
        folded-over layer's fold edge, not a corner of it (default False; the trousers'
        True, :attr:`by_category`).
    by_category : dict of str to dict
        Fields set otherwise for a garment category, ``{category: {field: value}}``: the
        episode of a garment of that category runs with them (:meth:`for_category`), the
        other garments with the fields above. Default ``{"trousers": {"flat_error_px": 15.0,
        "stop_when_flat": True, "flap_peak": True}, "short-sleeve-top": {"replan_refused":
        True}}`` (:data:`FLATTEN_BY_CATEGORY`); a table given replaces it whole (``{}``: every
        garment with the fields above).
    drag_radius_px : float
        With ``gain_model="mask"``: the geodesic distance through the garment's mask at which
        a pull's drag falls to nothing, pixels (> 0; default 60).
    replan_refused : bool
        With a ``step_risk_px`` and ``reperceive``: where a view after the first leaves no pull
        worth its risk (every candidate refused by the gate, or every part blocked), plan that
        view again with no part blocked by an earlier step's target (the plan's
        ``done_targets``), gate those pulls the same way, and stop only when they are refused
        too (default False; the short sleeve top's True, :attr:`by_category`). The block keeps
        a part that one pull left taut from being pulled again; at the short sleeve top's gate
        stops most of ``e`` lies on blocked nodes. The trousers lost with it on tuning.
    rank_by_gain : bool
        With a ``step_risk_px``: try the candidate pulls worth their risk in the order of their
        predicted gain, best first, instead of the plan's (default False).
    on_failure : str
        After a failed step: ``"continue"`` (default) or ``"stop"``.
    grasp_radius : float
        As for :class:`FoldConfig` (default 0.04 m).
    lift_height : float
        Height of the line carry, metres (default 0.03): low, so that the grasped part slides
        over the table and the rest of the garment is not hauled along.
    release_height : float
        The dragged part is let go this far above the table, metres (default 0: put down).
    top_layer : float or None
        The gripper holds only the garment vertices within this height (metres) of the
        highest one in reach (default 0.004, less than the 6 mm between two stacked layers
        of the 3 mm-radius cloth): the picked contour node of a folded or bunched part is its
        upper layer, and pulling it alone unfolds the part where holding every layer hauled
        the garment along. None: every layer.
    max_carry : float or None
        A node is carried at most this far (metres) towards its target in one step, then the
        garment is seen again (default 0.05). A light garment lying flat slides over the table
        as a whole once a pull takes up its slack, so a long pull translates the garment
        rather than spreading it. None: all the way.
    timeout_s, gripper_dwell_s, tracking_tolerance, slip_tolerance, settle_s, timing,
    robot_only_transits
        As for :class:`FoldConfig` (same defaults).
    carry_speed, carry_acceleration : float or None
        As for :class:`FoldConfig` (defaults 0.1 m/s and 0.5 m/s^2: the drag pulls the
        part over the table).
    """

    removed_fields = REMOVED_FIELDS

    max_steps: int = 4
    n_nodes: int = 64
    reperceive: bool = True
    candidates: int = 3
    neighbour_steps: int = 3
    match: str = "warp"
    stop_when_worse: bool = True
    worse_tolerance: float = 0.1
    flat_error_px: float = 10.0
    stop_when_flat: bool = False
    step_risk_px: float | None = FLATTEN_STEP_RISK_PX
    gain_model: str = "contour"
    gain_slide: float | dict[str, float] = field(default_factory=lambda: dict(FLATTEN_GAIN_SLIDE))
    flap_peak: bool = False
    by_category: dict[str, dict[str, object]] = field(
        default_factory=lambda: {c: dict(f) for c, f in FLATTEN_BY_CATEGORY.items()}
    )
    drag_radius_px: float = FLATTEN_DRAG_RADIUS_PX
    replan_refused: bool = False
    rank_by_gain: bool = False
    on_failure: str = "continue"
    grasp_radius: float = 0.04
    lift_height: float = 0.03
    release_height: float = 0.0
    top_layer: float | None = 0.004
    max_carry: float | None = 0.05
    timeout_s: float = 1.0
    gripper_dwell_s: float = 0.3
    tracking_tolerance: float = 0.01
    slip_tolerance: float = 0.03
    settle_s: float = 0.5
    timing: str = "through"
    robot_only_transits: bool = True
    carry_speed: float | None = FLATTEN_CARRY_SPEED
    carry_acceleration: float | None = FLATTEN_CARRY_ACCELERATION

    def __post_init__(self) -> None:
        for name in ("max_steps", "candidates", "n_nodes"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ConfigError(f"FlattenConfig.{name} must be an integer >= 1, got {value!r}")
        if isinstance(self.neighbour_steps, bool) or not isinstance(self.neighbour_steps, int):
            raise ConfigError(
                f"FlattenConfig.neighbour_steps must be an integer, got {self.neighbour_steps!r}"
            )
        check_non_negative(self, "neighbour_steps", "worse_tolerance", "flat_error_px")
        check_flags(
            self, "stop_when_worse", "rank_by_gain", "stop_when_flat", "flap_peak",
            "replan_refused",
        )  # fmt: skip
        if not isinstance(self.match, str) or self.match not in MATCHES:
            raise ConfigError(f"FlattenConfig.match must be one of {MATCHES}, got {self.match!r}")
        check_common_fields(self)
        check_positive(self, "top_layer", "max_carry", "step_risk_px", "drag_radius_px")
        _check_table("gain_slide", self.gain_slide, 0.0, 1.0)
        _check_by_category(self)
        if self.drag_radius_px is None:
            raise ConfigError("FlattenConfig.drag_radius_px must be a number, got None")
        if not isinstance(self.gain_model, str) or self.gain_model not in GAIN_MODELS:
            raise ConfigError(
                f"FlattenConfig.gain_model must be one of {GAIN_MODELS}, got {self.gain_model!r}"
            )

    def slide_for(self, category: str) -> float:
        """The share of the carry the garment of ``category`` is predicted to slide
        (:attr:`gain_slide`)."""
        if isinstance(self.gain_slide, dict):
            return float(self.gain_slide.get(category, 0.0))
        return float(self.gain_slide)

    @classmethod
    def from_mapping(cls, values: dict[str, Any]) -> FlattenConfig:
        """A config from ``{field: value}`` (:meth:`JsonConfig.from_mapping`); a removed field
        (:data:`REMOVED_FIELDS`) at its off value is left out, one set otherwise raises
        :class:`ConfigError`, as does an unknown field."""
        return super().from_mapping(_by_category_without_removed(values))

    def for_category(self, category: str) -> FlattenConfig:
        """The config a garment of ``category`` is flattened with: :attr:`by_category`'s
        fields for it in place of these (no ``by_category`` left)."""
        return replace(self, by_category={}, **self.by_category.get(category, {}))

    def step_options(self) -> StepOptions:
        """The options of one flatten step (a low line carry)."""
        return StepOptions(
            carry=Carry(
                "line", lift_height=self.lift_height, speed=self.carry_speed,
                acceleration=self.carry_acceleration,
            ),
            grasp_radius=self.grasp_radius,
            release_height=self.release_height, overfold=0.0, top_layer=self.top_layer,
            max_carry=self.max_carry, timeout_s=self.timeout_s,
            gripper_dwell_s=self.gripper_dwell_s, tracking_tolerance=self.tracking_tolerance,
            slip_tolerance=self.slip_tolerance, settle_s=self.settle_s, timing=self.timing,
            robot_only_transits=self.robot_only_transits,
        )  # fmt: skip
