"""A workcell with one simulated garment: the world that the fold and flatten pipelines act on.

The garment is a synthetic outline of a category (drawn per seed) scaled to fit Baxter's
top-down reach: grasp points lie within about 0.45-0.85 m in front of the robot, so garments
are built at ``scale`` of their sampled size and centred at ``position``. The overhead camera
hangs 0.9 m above the table over the garment; a second camera (:data:`VIDEO_CAMERA`) watches
Baxter from across the table for videos. Both arms wait in their parked pose, out of the
overhead view, whenever the pipeline looks.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from graphcloth.garments import sample_shape
from graphcloth.pipeline.perception import Observation, segment_garment, table_region
from graphcloth.pipeline.scoring import covered_area
from graphcloth.pipeline.workcell import VIDEO_CAMERA, pipeline_spec, pipeline_workcell
from planners.motion import MotionPlanner
from robots.baxter import ARMS, PARKED_POSE, arm_joint_names, load_baxter
from robots.checks import ArgumentValueError, as_generator, as_seed, check_number, check_vector
from robots.cloth import (
    Cloth,
    ClothSolver,
    Fabric,
    add_garment,
    crumple,
    drag,
)
from robots.mujoco_baxter import grasp_site_name
from robots.rendering import CameraRenderer
from robots.rest import Rest, come_to_rest
from robots.scene import OVERHEAD_CAMERA, Table, workcell_obstacles
from robots.simulation import Simulation

__all__ = [
    "FOLD_LAYOUT", "GARMENT_STATES", "VIDEO_CAMERA", "GarmentScene", "SceneConfig",
    "fold_scene_fields", "laid_position", "make_scene",
]  # fmt: skip

GARMENT_STATES = ("flat", "displaced", "crumpled")
#: The fold and flatten workcell's solver: 4 ms steps solved by Newton (CG at 4 ms left the
#: cloth jittering, never at rest). With the 4 cm mesh a fold step costs about a third of
#: the CPU of 2 ms CG steps on a 3 cm mesh (README "Speed", ``benchmarks/bench_sim.py``).
#: Piles and carts keep :class:`ClothSolver`'s defaults.
FOLD_SOLVER = ClothSolver(timestep=0.004, method="newton")
#: The fold and flatten workcell's cloth damping (MuJoCo flex ``damping``: Rayleigh damping of
#: the elasticity, s; :attr:`robots.cloth.Fabric.damping`), the fabric's own. Ten times more
#: (0.02 s) did not hold released folds better over the tuning seeds (README "A fold that
#: springs back"), so it stays an option (``SceneConfig.cloth_damping``).
FOLD_CLOTH_DAMPING = 0.002
#: The garment rests once every vertex is slower than this, m/s (the test before the window).
REST_INSTANT_SPEED = 0.01
#: ... or once every vertex moved slower than this on average over :data:`REST_WINDOW_S`, m/s
#: (1 mm in 0.25 s: a vertex that jitters on the spot in contact does not hold the wait up).
REST_SPEED = 0.004
#: The window of that test, s.
REST_WINDOW_S = 0.25


@dataclass(frozen=True)
class SceneConfig:
    """How a garment scene is built.

    Attributes
    ----------
    category : str
        Garment category (see :data:`graphcloth.garments.CATEGORIES`).
    seed : int
        Draws the garment's shape and, for a disturbed state, the drag or crumple.
    state : str
        ``"flat"``, ``"displaced"`` (flat, then a seeded drag of one part) or ``"crumpled"``.
    scale : float
        Size of the garment relative to the sampled one (> 0), at most: see
        ``max_half_length``.
    max_half_length : float
        The garment is shrunk further where needed so that it reaches at most this far
        towards and away from Baxter from its centre, metres (long trousers at ``scale``
        would hang over the table's near edge, 0.23 m from the centre).
    position : tuple of float
        World (x, y) of the garment's centre, metres (before ``far_edge_x`` moves it).
    far_edge_x : float or None
        Where set, the garment is moved from ``position`` towards Baxter (never away) until
        its far edge (the outline's largest world x) lies at most this far, metres: Baxter's
        top-down reach at the grasp's lowest height ends near x 0.82 m over the garment's
        middle (``benchmarks/fold_reach.py``), and the trousers' waist targets at the far
        edge lie beyond it. A garment moved so far that its near edge would leave the table
        raises (see ``table_x_range``). None: centred at ``position``. With 0.82 and
        ``max_half_length`` 0.18 the trousers placed 30/40 held-out flat nodes against 23/40
        (seeds 140-159; README "Simulated folding"); the tops gained nothing held out. Not
        SceneConfig's default: the same trousers flattened worse held out (displaced
        120-139, 0.22 -> 0.01, ending worse 1 -> 5; with fresh 200-239, 60 seeds, 0.135 ->
        0.093); the fold task's, for the trousers (:data:`FOLD_LAYOUT`).
    table_x_range : tuple of float
        The table top's extent along x, metres (:class:`robots.scene.Table`; default from
        x 0.45): from 0.30 (the storage table's) a garment laid nearer still lies on it, and
        Baxter reaches top-down from x 0.30.
    edge_length : float
        Cloth mesh resolution, metres (4 cm: 3 cm cost 2-3x the CPU per fold step, README
        "Speed, fourth pass").
    self_collision : bool
        Whether the cloth collides with itself (:class:`robots.cloth.Fabric`).
    cloth_damping : float
        Rayleigh damping of the cloth's elasticity, s (>= 0; :attr:`robots.cloth.Fabric.damping`);
        default :data:`FOLD_CLOTH_DAMPING`.
    table_plane : bool
        Whether the cloth meets the table top as a plane, vertex by vertex
        (:func:`robots.cloth.add_garment`'s ``table_plane``), instead of its box.
    solver : ClothSolver
        MuJoCo solver settings (:class:`robots.cloth.ClothSolver`); default
        :data:`FOLD_SOLVER`, 4 ms Newton steps (``ClothSolver()``: the 2 ms CG steps before).
    settle_s : float
        Simulated seconds the garment settles after being placed or disturbed.
    image_size : tuple of int
        Overhead image (width, height), pixels.
    video_size : tuple of int
        Video frame (width, height), pixels.
    """

    category: str
    seed: int = 0
    state: str = "flat"
    scale: float = 0.45
    max_half_length: float = 0.2
    position: tuple[float, float] = (0.68, 0.0)
    far_edge_x: float | None = None
    table_x_range: tuple[float, float] = Table().x_range
    edge_length: float = 0.04
    self_collision: bool = True
    cloth_damping: float = FOLD_CLOTH_DAMPING
    table_plane: bool = False
    solver: ClothSolver = FOLD_SOLVER
    settle_s: float = 1.0
    image_size: tuple[int, int] = (640, 480)
    video_size: tuple[int, int] = (320, 240)

    def __post_init__(self) -> None:
        if self.state not in GARMENT_STATES:
            raise ArgumentValueError(
                f"garment state must be one of {GARMENT_STATES}, got {self.state!r}"
            )
        check_number(self.scale, "scale", minimum=0.0, low_open=True)
        check_number(self.max_half_length, "max_half_length", minimum=0.0, low_open=True)
        check_number(self.edge_length, "edge_length", minimum=0.0, low_open=True)
        check_number(self.cloth_damping, "cloth_damping", minimum=0.0)
        check_number(self.settle_s, "settle_s", minimum=0.0, maximum=60.0)
        check_vector(self.position, "position", length=2)
        if self.far_edge_x is not None:
            check_number(self.far_edge_x, "far_edge_x")
        near, far = check_vector(self.table_x_range, "table_x_range", length=2)
        if not near < far:
            raise ArgumentValueError(f"table_x_range must be increasing, got {self.table_x_range}")
        for name in ("image_size", "video_size"):
            width, height = check_vector(getattr(self, name), name, length=2)
            if not (16 <= width <= 4096 and 16 <= height <= 4096) or width % 1 or height % 1:
                raise ArgumentValueError(
                    f"{name} must be (width, height) integers in [16, 4096], got "
                    f"{getattr(self, name)}"
                )
        as_seed(self.seed, name="SceneConfig.seed")


#: The fold task's layout per garment kind: the :class:`SceneConfig` fields with which the
#: fold entry points (``graphcloth experiment fold``, ``graphcloth sim fold``,
#: ``GarmentFold-v0``, ``benchmarks/bench_sim.py``) lay a garment, under their own scene
#: options (:func:`fold_scene_fields`); flattening keeps :class:`SceneConfig`'s defaults. The
#: trousers' waist targets lie beyond Baxter's top-down reach (x 0.82-0.84 m) where the
#: defaults lay them (x 0.48-0.88 m): shrunk 10 % and moved to x 0.46-0.82 every fold runs
#: (README "Simulated folding"); flattened so they did worse held out, hence by task.
FOLD_LAYOUT: Mapping[str, Mapping[str, object]] = MappingProxyType(
    {"trousers": MappingProxyType({"far_edge_x": 0.82, "max_half_length": 0.18})}
)


def fold_scene_fields(
    category: str, scene: Mapping[str, object] | None = None
) -> dict[str, object]:
    """The :class:`SceneConfig` fields (beyond category, seed and state) of a fold scene of
    ``category``: :data:`FOLD_LAYOUT`'s for it, with ``scene``'s over them (e.g.
    ``{"far_edge_x": None, "max_half_length": 0.2}`` lays trousers as flattening does).

    Returns
    -------
    dict
        Field name -> value, empty where neither sets any.
    """
    return {**FOLD_LAYOUT.get(category, {}), **(scene or {})}


def laid_position(config: SceneConfig, outline: np.ndarray, scale: float) -> tuple[float, float]:
    """World (x, y) of the garment's centre: ``config.position``, moved towards Baxter where
    ``config.far_edge_x`` needs it.

    Parameters
    ----------
    config : SceneConfig
    outline : np.ndarray, shape (N, 2)
        The garment's outline in its canonical frame (its y becomes world -x), unscaled.
    scale : float
        The scale it is built at.

    Raises
    ------
    ArgumentValueError
        The move would put the garment's near edge off the table (``config.table_x_range``).
    """
    x, y = (float(v) for v in config.position)
    along = -scale * np.asarray(outline, dtype=float)[:, 1]  # world x about the centre
    if config.far_edge_x is None or x + along.max() <= config.far_edge_x:
        return x, y
    x = config.far_edge_x - float(along.max())
    near = x + float(along.min())
    if near < config.table_x_range[0]:
        raise ArgumentValueError(
            f"with far_edge_x {config.far_edge_x} the garment's near edge lies at x {near:.3f} m, "
            f"off the table (from x {config.table_x_range[0]}): lower table_x_range's start or "
            "max_half_length"
        )
    return x, y


def _parked_full_q(robot) -> np.ndarray:
    q = robot.reference_q.copy()
    names = list(robot.full_joint_names)
    for arm in ARMS:
        for name, value in zip(arm_joint_names(arm), PARKED_POSE[arm], strict=True):
            q[names.index(name)] = value
    return q


class GarmentScene:
    """Baxter, the table, cameras and one cloth garment, compiled and simulated.

    Build it with :func:`make_scene`. Attributes: ``config``, ``scale`` (the one used),
    ``position`` (the garment's centre, world (x, y), m: :func:`laid_position`),
    ``workcell``, ``simulation``, ``cloth``, ``planners`` (one :class:`MotionPlanner` per arm,
    the table as obstacle),
    ``home`` (each arm's parked configuration), ``region`` (table part of the overhead image),
    ``flat_mask`` (the overhead mask of the garment lying flat, the flattening target) and
    ``flat_area`` (its covered area, m^2). Call :meth:`close` to free the renderers.
    """

    def __init__(self, config: SceneConfig, *, cache: str | None = None) -> None:
        self.config = config
        width, height = config.image_size
        shape = sample_shape(config.category, rng=config.seed)
        self.shape = shape
        # The overhead image mirrors the table (image right = world -y, image down = world
        # -x): mirror the outline's y, then turn it by -90 deg, so that the garment appears in
        # the image as in its canonical frame, neck or waist away from Baxter.
        # the outline's y becomes the world x (towards and away from Baxter)
        self.scale = min(config.scale, config.max_half_length / np.abs(shape.outline[:, 1]).max())
        self.position = laid_position(config, shape.outline, self.scale)
        self.workcell = pipeline_workcell(
            self.position, config.image_size, table_x_range=config.table_x_range
        )
        spec = pipeline_spec(self.workcell, cache=cache)
        spec.visual.global_.offwidth = max(width, config.video_size[0], 640)
        spec.visual.global_.offheight = max(height, config.video_size[1], 480)
        mirror = np.array([1.0, -1.0]) * self.scale
        keypoints = {name: point * mirror for name, point in shape.keypoints.items()}
        self.garment = add_garment(
            spec,
            shape.outline * mirror,
            keypoints_m=keypoints,
            position=self.position,
            yaw=-np.pi / 2,
            fabric=Fabric(
                edge_length=config.edge_length,
                self_collision=config.self_collision,
                damping=config.cloth_damping,
            ),
            name="garment",
            # grasps are kinematic attachments, so finger contacts add nothing to holding the
            # cloth; but the closed fingers snag the coarse mesh, and at release the
            # retreating gripper carries a folded part up and drops it off its target.
            # Self-collision and table contacts stay.
            robot_contact=False,
            table_plane=config.table_plane,
            solver=config.solver,
        )
        model = spec.compile()
        robot = load_baxter()
        self._cache = cache
        self._robot_simulation: Simulation | None = None
        self.simulation = Simulation(model, robot.full_joint_names)
        self.simulation.set_joint_positions(_parked_full_q(robot))
        self.cloth = Cloth(model, self.simulation.data, self.garment)
        obstacles = workcell_obstacles(self.workcell)
        self.planners = {
            arm: MotionPlanner(load_baxter(arm).add_obstacles(obstacles)) for arm in ARMS
        }
        self.home = {arm: np.array(PARKED_POSE[arm], dtype=float) for arm in ARMS}
        camera = self.workcell.overhead()
        self.camera = camera
        self.region = table_region(camera, self.workcell.table)
        self._overhead = CameraRenderer(model, height, width)
        # video frames are looked at, not measured: without anti-aliasing they render ~2x
        # faster in software OpenGL (measured with the former benchmarks/bench_cloth.py)
        self._video = CameraRenderer(model, config.video_size[1], config.video_size[0], samples=0)
        self.settle(config.settle_s)
        self.flat_mask = self.observe().mask
        self.flat_area = covered_area(self.cloth.vertices())
        rng = as_generator(config.seed, name="GarmentScene")
        if config.state == "displaced":
            drag(self.simulation, self.cloth, rng, distance=(0.08, 0.15), margin=0.1)
        elif config.state == "crumpled":
            crumple(self.simulation, self.cloth, rng, margin=0.2)

    @property
    def robot_simulation(self) -> Simulation:
        """The same workcell without the garment, for motions that leave the cloth alone.

        The cloth never touches Baxter's links (``robot_contact=False``), so while nothing is
        held the arm's motion cannot move it: an empty-handed transit runs here, about 70x
        faster than beside the cloth, and :meth:`Simulation.copy_robot_state` carries the
        arm's state between the two. Built on first use, with the garment scene's time step.
        """
        if self._robot_simulation is None:
            spec = pipeline_spec(self.workcell, cache=self._cache)
            spec.option.timestep = self.simulation.model.opt.timestep
            self._robot_simulation = Simulation(spec.compile(), self.simulation.joint_names)
        return self._robot_simulation

    @property
    def table_top_z(self) -> float:
        """Height of the table top, metres."""
        return self.workcell.table.top_z

    def settle(self, duration: float) -> Rest:
        """Let the garment come to rest, for at most ``duration`` simulated seconds.

        It rests once every vertex is slower than :data:`REST_INSTANT_SPEED`, or once every
        vertex moved less than :data:`REST_SPEED` x :data:`REST_WINDOW_S` over the last
        :data:`REST_WINDOW_S` (:func:`robots.rest.come_to_rest`): the second catches a
        cloth that has stopped but for a few vertices jittering in contact.

        Returns
        -------
        robots.rest.Rest
            How long it waited and which test (or the cap) ended the wait.
        """
        return come_to_rest(
            self.simulation, self.cloth.vertices, duration, window_s=REST_WINDOW_S,
            rest_speed=REST_SPEED, instant_speed=REST_INSTANT_SPEED,
            velocities=self.cloth.velocities,
        )  # fmt: skip

    def arm_q(self, arm: str) -> np.ndarray:
        """Current configuration of one arm, radians (shape (7,))."""
        names = list(self.simulation.joint_names)
        q = self.simulation.joint_positions()
        return np.array([q[names.index(n)] for n in arm_joint_names(arm)])

    def grasp_site(self, arm: str) -> np.ndarray:
        """World pose (4, 4) of one gripper's grasp point."""
        return self.simulation.site_pose(grasp_site_name(arm))

    def observe(self) -> Observation:
        """Render the overhead RGB-D view and segment the garment in it."""
        data = self.simulation.data
        rgb = self._overhead.rgb(data, OVERHEAD_CAMERA)
        depth = self._overhead.depth(data, OVERHEAD_CAMERA)
        return Observation(rgb, depth, segment_garment(rgb, self.region), self.camera)

    def coverage(self) -> float:
        """Garment area seen from above / its flat area (SoftGym's normalised coverage)."""
        return covered_area(self.cloth.vertices()) / self.flat_area

    def video_frame(self) -> np.ndarray:
        """RGB frame (H, W, 3) uint8 from :data:`VIDEO_CAMERA`."""
        return self._video.rgb(self.simulation.data, VIDEO_CAMERA)

    def close(self) -> None:
        """Release the renderers' OpenGL contexts."""
        self._overhead.close()
        self._video.close()

    def __enter__(self) -> GarmentScene:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


def make_scene(
    category: str, *, seed: int = 0, state: str = "flat", cache: str | None = None, **options
) -> GarmentScene:
    """Build a :class:`GarmentScene` (options: the other fields of :class:`SceneConfig`)."""
    return GarmentScene(SceneConfig(category, seed=seed, state=state, **options), cache=cache)
