"""The tuned values of a fold episode (:class:`FoldConfig`), and what every episode config
shares: loading from a TOML or JSON file (``--config FILE`` on the CLI), JSON round trips and
field checks. The flatten episode's is :mod:`graphcloth.pipeline.flatten_config`.

Each field's default is documented once, in its class's docstring; the measurements that
chose them are in the README's measured sections. A config is validated when it is made, so a
wrong value fails with the field's name before any simulation starts.
"""

from __future__ import annotations

import dataclasses
import json
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any, ClassVar, Self, TypeVar

from graphcloth.pipeline.results import FAILURE_POLICIES
from graphcloth.pipeline.scoring import DEFAULT_PLACE_RADIUS
from graphcloth.pipeline.step_options import StepOptions
from planners.motion.carries import CARRY_KINDS, TIMINGS, Carry
from planners.task import FOLD_STEPS
from robots.checks import ArgumentTypeError

__all__ = [
    "ConfigError",
    "FoldConfig",
    "StepOptions",
    "load_config",
    "read_config_file",
]


#: Default grasp-point speed (m/s) and acceleration (m/s^2) of a fold's carry, timed through
#: its waypoints (:attr:`FoldConfig.carry_speed`).
FOLD_CARRY_SPEED = 0.2
FOLD_CARRY_ACCELERATION = 0.5
#: :class:`FoldConfig` fields of earlier passes that were removed once they lost their
#: held-out measurement, each with the value that left it off (README "Simulated folding and
#: flattening"): a saved config (a run's ``result.json`` or trial record) that has one at that
#: value still loads, one that set it is refused (:meth:`JsonConfig.from_mapping`).
#: ``patch_timeconst``: the held patch soft but for the grasped vertex, fresh held out
#: 220-229 flat + 220-224 displaced 25/60, 36/45, 19/30 against the defaults' 32/60, 35/45,
#: 19/30 (the fifteenth pass). ``held_edge_reach``, ``held_edge_width``, ``held_edge_roles``:
#: the grasp holding a strip along the fold line (on the sleeve folds), fresh held out
#: 240-249 flat + 240-244 displaced and 250-259 flat 45/100 and 54/75 against the defaults'
#: 42/100 and 54/75, its sleeve folds 23/48 against 28/48 on the short sleeve top (the
#: eighteenth pass). ``press_crease``, ``press_target``, ``press_hold_s``: the closed
#: gripper pressing the crease after each release with a pad touching the cloth, lost on
#: tuning seeds (short sleeve top flat 0-1 1/8 against 3/8, on the node 5/16; the crease
#: 4.6-5.1 cm high before a press and 4.2-4.6 cm after; the eighteenth pass).
FOLD_REMOVED_FIELDS = MappingProxyType(
    {
        "patch_timeconst": None,
        "held_edge_reach": None,
        "held_edge_width": 0.01,
        "held_edge_roles": [],
        "press_crease": False,
        "press_target": "crease",
        "press_hold_s": 0.3,
    }
)
#: :class:`~graphcloth.pipeline.scene.SceneConfig` fields removed the same way, read from a
#: trial config's ``"scene"`` entry (:func:`graphcloth.pipeline.experiments.fold_trial`):
#: the crease strips (``crease_edge_length`` None left them off, ``crease_half_width`` was
#: their width), held out 33/60 and 30/45 against the defaults' 31/60 and 28/45 at 3.2x the
#: CPU a step (the fourteenth pass).
SCENE_REMOVED_FIELDS = MappingProxyType({"crease_edge_length": None, "crease_half_width": 0.03})


class ConfigError(ValueError):
    """A config value out of range, an unknown field, or an unreadable config file."""


class JsonConfig:
    """``to_json`` / ``from_mapping`` for a config dataclass: its fields as plain JSON types,
    and back (unknown fields are an error). The episode configs inherit it.

    A subclass lists the fields it removed in :attr:`removed_fields` (each with the value
    that left it off) and the record keeping their figures in :attr:`removed_record`: a saved
    config with one at that value still loads, one that sets it is refused."""

    removed_fields: ClassVar[Mapping[str, object]] = MappingProxyType({})
    removed_record: ClassVar[str] = "docs/results/simulated-folding-and-flattening.md"

    def to_json(self) -> dict[str, Any]:
        """The fields as a JSON-ready dict (what ``result.json`` records)."""
        return config_to_json(self)

    @classmethod
    def from_mapping(cls, values: dict[str, Any]) -> Self:
        """A config from ``{field: value}``; a field of :attr:`removed_fields` at its off value
        is left out, one set otherwise and unknown fields raise :class:`ConfigError`."""
        if isinstance(values, dict) and cls.removed_fields:
            # anything but a dict is refused by config_from_mapping's own checks
            values = drop_removed_fields(
                values, cls.removed_fields, cls.__name__, record=cls.removed_record
            )
        return config_from_mapping(cls, values)


def drop_removed_fields(
    values: dict[str, Any],
    removed: Mapping[str, object],
    where: str,
    *,
    record: str = "docs/results/simulated-folding-and-flattening.md",
) -> dict[str, Any]:
    """``values`` without the ``removed`` fields that are at their off value.

    Parameters
    ----------
    values : dict
        A saved config's fields, ``{field: value}``.
    removed : mapping
        Each removed field's name to the value that left it off.
    where : str
        The config's name in the message (``"FoldConfig"``, ...).
    record : str
        The record that keeps the removed fields' figures, named in the message.

    Raises
    ------
    ConfigError
        A removed field set to anything but its off value: the config asks for what the
        code no longer does.
    """
    kept = dict(values)
    for name, off in removed.items():
        if name in kept and kept.pop(name) != off:
            raise ConfigError(
                f"{where}.{name} was removed (it lost its held-out measurement, {record}); "
                "a config that sets it cannot be run"
            )
    return kept


def _number(config: object, name: str) -> float | None:
    value = getattr(config, name)
    if value is not None and (isinstance(value, bool) or not isinstance(value, int | float)):
        raise ConfigError(f"{type(config).__name__}.{name} must be a number, got {value!r}")
    return value


def check_positive(config: object, *names: str, infinite: bool = False) -> None:
    """Each field in (0, inf) (``infinite``: (0, inf]); a field may be None."""
    for name in names:
        value = _number(config, name)
        if value is not None and not (value > 0 and (infinite or math.isfinite(value))):
            allowed = "(0, inf]" if infinite else "(0, inf)"
            raise ConfigError(f"{type(config).__name__}.{name} must be in {allowed}, got {value}")


def check_non_negative(config: object, *names: str) -> None:
    for name in names:
        value = _number(config, name)
        if value is None or not (value >= 0 and math.isfinite(value)):
            raise ConfigError(f"{type(config).__name__}.{name} must be in [0, inf), got {value}")


def check_flags(config: object, *names: str) -> None:
    for name in names:
        value = getattr(config, name)
        if not isinstance(value, bool):
            raise ConfigError(
                f"{type(config).__name__}.{name} must be true or false, got {value!r}"
            )


def check_common_fields(config: JsonConfig) -> None:
    """The fields every episode config of arm steps has (:class:`FoldConfig`,
    :class:`~graphcloth.pipeline.flatten_config.FlattenConfig`)."""
    name = type(config).__name__
    check_flags(config, "reperceive")
    if not isinstance(config.on_failure, str) or config.on_failure not in FAILURE_POLICIES:
        raise ConfigError(
            f"{name}.on_failure must be one of {FAILURE_POLICIES}, got {config.on_failure!r}"
        )
    check_positive(config, "grasp_radius", "lift_height", "tracking_tolerance")
    check_positive(config, "timeout_s", infinite=True)  # inf: plan until solved
    check_positive(config, "slip_tolerance")
    check_non_negative(config, "release_height", "gripper_dwell_s", "settle_s")
    if not isinstance(config.timing, str) or config.timing not in TIMINGS:
        raise ConfigError(f"{name}.timing must be one of {TIMINGS}, got {config.timing!r}")
    check_positive(config, "carry_speed", "carry_acceleration")
    check_flags(config, "robot_only_transits")


#: A fold whose target lies at the edge of the arm's reach is released this far short of it,
#: metres, where nothing nearer is reachable (trousers' waist, 0.46 m from the hem: the right
#: arm's carry ran out of IK in its last 2 cm; within the place radius).
FOLD_SHORT_RELEASES_M = (0.01, 0.02)


@dataclass(frozen=True)
class FoldConfig(JsonConfig):
    """How a fold episode perceives, carries and scores (:func:`run_fold_episode`).

    Attributes
    ----------
    up : (float, float)
        Image direction from the garment's bottom to its top (default ``(0, -1)``: the scenes
        lay garments with the neck or waist away from Baxter, image up).
    reperceive : bool
        Look again before every step after the first (default True): the step's pick and place
        pixels snap to the nearest leaf (pick) and node (place) of the new skeleton within
        ``snap_radius_px``, and their depths are read from the new view, so that a garment a
        previous fold pulled along is grasped where it now lies.
    snap_radius_px : float
        Snap radius, pixels (default 40, about 9 cm on the table: a fold drags the rest of the
        garment by up to about 6 cm).
    on_failure : str
        After a failed step: ``"continue"`` (default) with the next one, or ``"stop"``.
    place_radius : float
        A step is correct when the grasped vertex ends within this horizontal distance of its
        place target, metres (default
        :data:`~graphcloth.pipeline.scoring.DEFAULT_PLACE_RADIUS`, 0.03).
    grasp_radius : float
        Garment vertices within this distance of the closed gripper's grasp point are held,
        metres (default 0.04: the point stays 2.5 cm above the table, fingertip clearance, so
        it reaches about 3 cm sideways on the cloth, one mesh edge).
    carry : str
        Carry kind (:class:`planners.motion.Carry`): ``"arc"`` (default) turns the held part
        over about the fold line halfway between pick and place; ``"line"`` lifts it by
        ``lift_height``, carries it straight and lowers it.
    overfold : float
        The gripper releases this far beyond the place target, along the way from the pick,
        metres (default 0.015): a released fold springs back towards its pick by about the
        cloth's elastogravity length ``(B / (rho g)) ** (1 / 3)``, 1.0 cm for the default
        fabric, more where the folded part is large. A release beyond the arm's reach, or one
        the overhead view does not see over the garment (a part let go over the bare table
        slides off the layers under it), falls back to the target itself, and one beyond
        reach there to :data:`FOLD_SHORT_RELEASES_M` short of it. The step is still scored
        against the target.
    release_pause_s : float
        The arm holds still at the release point this long before the gripper lets go,
        simulated seconds (default 0; it stops sooner once the cloth rests): the part
        hanging from the gripper stops swinging first. On the tuning seeds (short sleeve top
        1 and 2, long sleeve top 2) 0.5 s cut the held node's mean move after the release
        from 3.1 to 2.1 cm and placed 8/11 folds against 5/11, but not on the held-out seeds
        100-104 (README, "The release"), hence not the default.
    release_open_s : float
        The gripper opens slowly: its hold on the cloth eases over this long before it lets
        go, simulated seconds (default 0: at once;
        :func:`graphcloth.pipeline.step_execution.ease_release`).
        0.3 s placed 19/40 short sleeve top folds on tuning seeds 0-9, as the defaults did: a
        fold that misses unfolds over the whole settling, not only as it is let go (README,
        "Laying a fold down"), hence not the default.
    lift_height : float
        Highest rise of an arc, height of a line carry, metres (default 0.1).
    release_height : float
        The held layer is let go this far above the layer under its place, metres
        (default 0.01).
    timeout_s : float
        OMPL time limit of each transit, seconds (default 1.0).
    gripper_dwell_s : float
        The arm holds still this long at each gripper event while the fingers move, seconds
        (default 0.3).
    tracking_tolerance : float
        The way back home is planned from the end of the pick and place and the arm stops
        within its tracking error of there (1.2e-3 rad seen): the largest joint gap accepted
        at a trajectory's start, radians (default 0.01).
    slip_tolerance : float
        A grasped vertex that ends farther than this beyond its distance from the grasp point
        at the grasp has slipped, metres (default 0.03).
    settle_s : float
        Simulated time the cloth settles after each step, seconds (default 0.5).
    timing : str
        ``"through"`` (default): the Cartesian moves (descent, carry, retreat) pass through
        their 1 cm IK waypoints at speed; ``"stop"``: the arm stops at each of them (11-12 s
        carries, :func:`planners.motion.pick_and_place`'s ``timing``).
    robot_only_transits : bool
        True (default): the empty-handed motions (to the grasp, home) run in the workcell
        without the garment, which they cannot touch (Baxter's links do not collide with the
        cloth), and the cloth settles after a step for as long as the way home and the
        settling took (less once it rests); False: everything runs beside the cloth.
    carry_speed, carry_acceleration : float or None
        With ``timing="through"``, the grasp point carries the held part at most this fast,
        m/s, and changes speed at most this fast, m/s^2 (:class:`planners.motion.Carry`);
        None: the joint limits alone.
    carry_end_speed : float or None
        With ``timing="through"``, the grasp point slows to at most this speed, m/s, over the
        carry's last ``carry_end_length`` metres (default None: no slower end). 0.05 m/s over
        5 cm placed 8/20 short sleeve top folds on tuning seeds 0-4, as the defaults did, at
        1.28x the CPU (README, "Laying a fold down").
    carry_end_length : float
        Metres (default 0.05).
    grasp_vertices : int or None
        The gripper holds at most this many of the vertices within ``grasp_radius``, nearest
        first (default None: every grasp slot, up to 6). The held vertices keep their
        offsets in the gripper's frame, which keeps its orientation along the arc: a patch of
        several is carried over unturned, its inner vertices held on the wrong side of the
        grasp; one is a pinch about which the flap turns over.
    pinch_roles : tuple of str
        The folds whose pick has one of these roles (:data:`planners.task.FOLD_STEPS`, e.g.
        ``"sleeve_left"``) hold only the nearest vertex, a pinch (``grasp_vertices`` 1), the
        others as ``grasp_vertices`` says (default empty: none).
    turn_patch : bool
        Turn the held patch over about the grasped vertex with the angle the arc has swept,
        as a wrist roll lays it face down (:mod:`graphcloth.pipeline.patch_turn`; default
        False: the patch keeps its offsets in the gripper's top-down frame, carried over
        unturned). On the tuning seeds 0-9 it placed 35/40 sleeve folds of both tops against
        26/40, 13/30 of their body folds against 19/30: let go, a turned body flap turns
        back like a page unless the carry slides back (``slide_back``; the record's "Tenth
        pass").
    turn_roles : tuple of str
        The folds whose pick has one of these roles (:data:`planners.task.FOLD_STEPS`) turn
        their patch as ``turn_patch`` does, whatever it says (default empty: none).
    slide_back : float
        The arc ends this far beyond its release and slides back onto it, metres (>= 0;
        default 0: it ends at the release; :class:`planners.motion.Carry`'s ``slide_back``;
        where the arm cannot make it, the plain arc). With ``turn_patch``, 0.03 placed 26/40,
        27/30 and 12/20 on the tuning seeds 0-9 (short sleeve top, long sleeve top,
        trousers; the defaults 21/40, 24/30, 11/20).
    """

    removed_fields = FOLD_REMOVED_FIELDS

    up: tuple[float, float] = (0.0, -1.0)
    reperceive: bool = True
    snap_radius_px: float = 40.0
    on_failure: str = "continue"
    place_radius: float = DEFAULT_PLACE_RADIUS
    grasp_radius: float = 0.04
    carry: str = "arc"
    overfold: float = 0.015
    release_pause_s: float = 0.0
    release_open_s: float = 0.0
    lift_height: float = 0.1
    release_height: float = 0.01
    timeout_s: float = 1.0
    gripper_dwell_s: float = 0.3
    tracking_tolerance: float = 0.01
    slip_tolerance: float = 0.03
    settle_s: float = 0.5
    timing: str = "through"
    robot_only_transits: bool = True
    carry_speed: float | None = FOLD_CARRY_SPEED
    carry_acceleration: float | None = FOLD_CARRY_ACCELERATION
    carry_end_speed: float | None = None
    carry_end_length: float = 0.05
    grasp_vertices: int | None = None
    pinch_roles: tuple[str, ...] = ()
    turn_patch: bool = False
    turn_roles: tuple[str, ...] = ()
    slide_back: float = 0.0

    def __post_init__(self) -> None:
        try:
            up = tuple(float(v) for v in self.up)
        except (TypeError, ValueError):
            up = ()
        if len(up) != 2 or up == (0.0, 0.0) or not all(math.isfinite(v) for v in up):
            raise ConfigError(f"FoldConfig.up must be a finite non-zero 2-vector, got {self.up!r}")
        object.__setattr__(self, "up", up)
        if not isinstance(self.carry, str) or self.carry not in CARRY_KINDS:
            raise ConfigError(f"FoldConfig.carry must be one of {CARRY_KINDS}, got {self.carry!r}")
        check_common_fields(self)
        check_positive(self, "snap_radius_px", "place_radius")
        check_non_negative(self, "overfold", "release_pause_s", "release_open_s", "slide_back")
        check_flags(self, "turn_patch")
        check_positive(self, "carry_end_speed", "carry_end_length")
        if self.carry_end_speed is not None and self.timing != "through":
            raise ConfigError(
                f"FoldConfig.carry_end_speed needs timing 'through', got timing {self.timing!r}"
            )
        held = self.grasp_vertices
        if held is not None and (isinstance(held, bool) or not isinstance(held, int) or held < 1):
            raise ConfigError(
                f"FoldConfig.grasp_vertices must be None or an integer >= 1, got {held!r}"
            )
        roles = sorted({pick for steps in FOLD_STEPS.values() for pick, _ in steps})
        for name in ("pinch_roles", "turn_roles"):
            value = getattr(self, name)
            if isinstance(value, str) or not all(
                isinstance(role, str) and role in roles for role in value
            ):
                raise ConfigError(
                    f"FoldConfig.{name} must be pick roles among {roles}, got {value!r}"
                )
            object.__setattr__(self, name, tuple(value))

    def step_options(self) -> StepOptions:
        """The options of one fold step."""
        return StepOptions(
            carry=Carry(
                self.carry, lift_height=self.lift_height, speed=self.carry_speed,
                acceleration=self.carry_acceleration, end_speed=self.carry_end_speed,
                end_length=self.carry_end_length, slide_back=self.slide_back,
            ),
            grasp_radius=self.grasp_radius, release_height=self.release_height,
            overfold=self.overfold, top_layer=None, max_carry=None, timeout_s=self.timeout_s,
            gripper_dwell_s=self.gripper_dwell_s, tracking_tolerance=self.tracking_tolerance,
            slip_tolerance=self.slip_tolerance, settle_s=self.settle_s, timing=self.timing,
            robot_only_transits=self.robot_only_transits, release_pause_s=self.release_pause_s,
            release_open_s=self.release_open_s, short_releases_m=FOLD_SHORT_RELEASES_M,
            grasp_vertices=self.grasp_vertices, turn_patch=self.turn_patch,
        )  # fmt: skip


Config = TypeVar("Config", bound=JsonConfig)


def config_to_json(config: object) -> dict[str, Any]:
    """A config dataclass's fields as plain JSON types (tuples as lists)."""
    return {
        item.name: list(value) if isinstance(value := getattr(config, item.name), tuple) else value
        for item in dataclasses.fields(config)
    }


def config_from_mapping(cls: type, values: dict[str, Any]):
    """The config dataclass ``cls`` from a mapping of its field names (lists as tuples: the
    inverse of :func:`config_to_json`).

    Raises
    ------
    ConfigError
        If ``values`` is not a mapping or names a field ``cls`` does not have.
    """
    if not isinstance(values, dict):
        raise ConfigError(
            f"a {cls.__name__} must be a table of fields, got {type(values).__name__}"
        )
    known = {item.name for item in dataclasses.fields(cls)}
    unknown = sorted(set(values) - known)
    if unknown:
        raise ConfigError(
            f"unknown {cls.__name__} field(s) {unknown}; expected some of {sorted(known)}"
        )
    return cls(**{key: tuple(v) if isinstance(v, list) else v for key, v in values.items()})


def read_config_file(path: str | Path) -> dict[str, Any]:
    """The fields of a ``.toml`` or ``.json`` config file, as a mapping (not yet checked).

    Raises
    ------
    FileNotFoundError, IsADirectoryError
        No such file, or a folder.
    ConfigError
        Not TOML or JSON by its suffix, not UTF-8 text, unparsable (numbers too long or
        nesting too deep included), or not one table / object at its top level.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".toml", ".json"):
        raise ConfigError(f"config file {path} must end in .toml or .json")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as error:
        raise ConfigError(f"config file {path} is not UTF-8 text: {error}") from error
    try:
        values = tomllib.loads(text) if suffix == ".toml" else json.loads(text)
    except (ValueError, RecursionError) as error:  # TOML / JSON errors, digits past the limit
        raise ConfigError(f"config file {path} cannot be parsed: {error}") from error
    if not isinstance(values, dict):
        raise ConfigError(f"config file {path} must hold one object, got {type(values).__name__}")
    return values


def load_config(path: str | Path, kind: type[Config]) -> Config:
    """Read an episode config of type ``kind`` (:class:`FoldConfig`, ``FlattenConfig``, ...)
    from a ``.toml`` or ``.json`` file.

    The file holds the fields to change from their defaults, at its top level (TOML: ``key =
    value`` lines; JSON: one object).

    Raises
    ------
    FileNotFoundError
        No such file.
    ConfigError
        Not TOML or JSON by its suffix, unparsable, or a field unknown or out of range.
    """
    values = read_config_file(path)
    try:
        return kind.from_mapping(values)
    except (TypeError, ValueError) as error:
        raise ConfigError(f"config file {path}: {error}") from error


def config_or_default(config: Config | None, kind: type[Config]) -> Config:
    """``config``, or ``kind()`` when it is None.

    Raises
    ------
    ArgumentTypeError
        ``config`` is neither None nor a ``kind``.
    """
    if config is None:
        return kind()
    if not isinstance(config, kind):
        raise ArgumentTypeError(f"config must be a {kind.__name__}, got {type(config).__name__}")
    return config
