"""Pile scenes: the items of a pile (categories, fabrics, towels) and one settled, rendered scene
with its ground truth (the MuJoCo world they fall in: :mod:`graphcloth.datasets.pile_world`).
:mod:`graphcloth.datasets.piles` writes and reads datasets of them."""

from __future__ import annotations

import colorsys
import json
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from graphcloth.datasets.pile_world import build_pile_world, settle_pile_world
from graphcloth.garments import check_category, sample_shape
from robots.checks import ArgumentValueError

#: The towel is not a garment category: its outline is a rectangle (:func:`towel_outline`).
TOWEL = "towel"


#: The reference pile: a towel, three tops and three shorts.
REFERENCE_ITEMS: tuple[str, ...] = (
    TOWEL,
    "short-sleeve-top",
    "long-sleeve-top",
    "short-sleeve-top",
    "shorts",
    "shorts",
    "shorts",
)


#: Towel size range at full scale (width, height), m: a hand towel.
TOWEL_SIZE = ((0.6, 0.8), (0.35, 0.5))


def towel_outline(rng: int | np.random.Generator) -> np.ndarray:
    """A towel: a rectangle of a hand towel's size, centred at the origin.

    Parameters
    ----------
    rng : int or numpy.random.Generator

    Returns
    -------
    np.ndarray, shape (4, 2)
        Corners, metres, counter-clockwise in (x, y).
    """
    generator = np.random.default_rng(rng)
    width = generator.uniform(*TOWEL_SIZE[0])
    height = generator.uniform(*TOWEL_SIZE[1])
    w, h = width / 2, height / 2
    return np.array([[-w, -h], [w, -h], [w, h], [-w, h]])


@dataclass(frozen=True)
class PileConfig:
    """How the scenes of a pile dataset are made (all recorded in the manifest).

    Attributes
    ----------
    items : tuple of str
        Category of each item (garment categories or ``"towel"``), at most 255.
    image_size : tuple of int
        (width, height), pixels.
    scale : float
        Garment size relative to the sampled full size (> 0).
    edge_length : float
        Cloth mesh resolution, m.
    center : tuple of float
        World (x, y) of the pile's centre, m (in front of Baxter, beside the basket).
    spread : float
        Standard deviation of the items' centres about ``center``, m.
    max_folds : int
        Each item is folded 0 to ``max_folds`` times before it falls.
    max_tilt_deg : float
        Largest tilt of an item as it falls, degrees.
    settle_s : float
        Longest simulated settling time, s.
    timestep : float
        Simulation step while the pile falls and settles, s.
    solver_iterations : int
        Most constraint-solver iterations per step while it settles.
    air_drag : float
        Drag on falling cloth, 1/s (terminal speed ``9.81 / air_drag`` m/s).
    camera_center : tuple of float
        Table point at the image centre, m.
    camera_height : float
        Overhead camera height above the table, m.
    close_colour_share : float
        Share of items (after the first) whose colour is a near copy of an earlier item's.
    fit_narrow_items : bool
        An item narrower than two mesh edges is meshed at half its width
        (:meth:`robots.pile.PileItem.meshable`) instead of failing the scene.
    """

    items: tuple[str, ...] = REFERENCE_ITEMS
    image_size: tuple[int, int] = (640, 480)
    scale: float = 0.45
    edge_length: float = 0.05
    center: tuple[float, float] = (0.75, 0.0)
    spread: float = 0.06
    max_folds: int = 2
    max_tilt_deg: float = 25.0
    settle_s: float = 2.5
    timestep: float = 0.004
    solver_iterations: int = 30
    air_drag: float = 8.0
    camera_center: tuple[float, float] = (0.75, -0.28)
    camera_height: float = 0.95
    close_colour_share: float = 0.3
    fit_narrow_items: bool = False

    def __post_init__(self) -> None:
        if not self.items:
            raise ArgumentValueError("a pile needs at least one item")
        if len(self.items) > 255:
            raise ArgumentValueError(f"at most 255 items fit a label image, got {len(self.items)}")
        for category in self.items:
            if category != TOWEL:
                check_category(category)
        width, height = self.image_size
        if width < 16 or height < 16:
            raise ArgumentValueError(f"image size must be at least 16x16, got {self.image_size}")
        for name in ("scale", "edge_length", "settle_s", "timestep", "camera_height"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ArgumentValueError(f"{name} must be positive, got {value}")
        if not isinstance(self.fit_narrow_items, bool):
            raise ArgumentValueError(
                f"fit_narrow_items must be a bool, got {self.fit_narrow_items!r}"
            )
        if not 0.0 <= self.close_colour_share <= 1.0:
            raise ArgumentValueError(
                f"close_colour_share must be in [0, 1], got {self.close_colour_share}"
            )

    def to_json(self) -> dict:
        """Plain JSON types (tuples as lists)."""
        return json.loads(json.dumps(asdict(self)))


def _colour(rng: np.random.Generator) -> tuple[float, float, float]:
    hue = rng.uniform()
    saturation = rng.uniform(0.25, 0.9)
    value = rng.uniform(0.4, 1.0)
    return tuple(float(c) for c in colorsys.hsv_to_rgb(hue, saturation, value))


def _near(colour: Sequence[float], rng: np.random.Generator) -> tuple[float, float, float]:
    """A colour hard to tell from ``colour``: hue within 0.03, saturation / value within 0.08."""
    h, s, v = colorsys.rgb_to_hsv(*colour)
    h = (h + rng.uniform(-0.03, 0.03)) % 1.0
    s = float(np.clip(s + rng.uniform(-0.08, 0.08), 0.0, 1.0))
    v = float(np.clip(v + rng.uniform(-0.08, 0.08), 0.0, 1.0))
    return tuple(float(c) for c in colorsys.hsv_to_rgb(h, s, v))


def sample_pile_items(
    categories: Sequence[str],
    rng: int | np.random.Generator,
    *,
    scale: float = 0.45,
    edge_length: float = 0.05,
    close_colour_share: float = 0.3,
):
    """Draw the items of a pile: an outline per category and a fabric look per item.

    Parameters
    ----------
    categories : sequence of str
        Garment categories or ``"towel"``.
    rng : int or numpy.random.Generator
    scale : float
        Outline size relative to the sampled full size.
    edge_length : float
        Cloth mesh resolution, m.
    close_colour_share : float
        Each item after the first copies an earlier item's colour, nearly, with this
        probability (where segmentation errs); the others draw hue, saturation and value.

    Returns
    -------
    list of robots.pile.PileItem
    """
    from robots.cloth import Fabric
    from robots.pile import PATTERNS, ClothLook, PileItem

    generator = np.random.default_rng(rng)
    items = []
    colours: list[tuple[float, float, float]] = []
    for category in categories:
        if category == TOWEL:
            outline = towel_outline(generator)
        else:
            outline = sample_shape(category, rng=generator).outline
        if colours and generator.uniform() < close_colour_share:
            rgb = _near(colours[int(generator.integers(len(colours)))], generator)
        else:
            rgb = _colour(generator)
        colours.append(rgb)
        pattern = str(generator.choice(PATTERNS, p=[0.5, 0.2, 0.15, 0.15]))
        second = _near(rgb, generator) if pattern == "melange" else _colour(generator)
        look = ClothLook(
            rgb=rgb,
            pattern=pattern,
            pattern_rgb=second,
            period=float(generator.uniform(0.02, 0.06)),
            angle=float(generator.uniform(0.0, np.pi)),
        )
        fabric = Fabric(
            edge_length=edge_length,
            mass_per_area=float(generator.uniform(0.15, 0.3)),
            friction=float(generator.uniform(0.6, 1.0)),
        )
        items.append(PileItem(outline * scale, category, look, fabric))
    return items


@dataclass(frozen=True, eq=False)
class PileScene:
    """One rendered pile and its ground truth.

    Attributes
    ----------
    index, seed : int
        Scene ``index`` of the dataset seeded ``seed``.
    rgb : np.ndarray, shape (H, W, 3) uint8
    depth : np.ndarray, shape (H, W) float32, metres
    labels : np.ndarray, shape (H, W) uint8
        0 = no cloth, k = item k (1-based) on top.
    intrinsics : np.ndarray, shape (3, 3)
        K for rows growing downwards, pixels.
    camera_to_world : np.ndarray, shape (4, 4)
        Camera pose (camera frame: x right, y up, looking along -z, as in MuJoCo / OpenGL).
    items : list of dict
        Per item: label, category, fabric look and material, visible pixel count.
    vertices : list of np.ndarray, shape (V_k, 3)
        Settled vertices of each item, world frame, m.
    triangles : list of np.ndarray, shape (T_k, 3)
    simulated_s : float
        Settling time simulated, s (``config.settle_s`` if the pile did not come to rest).
    final_speed : float
        Fastest vertex when rendered, m/s (below 0.05 once at rest).
    wall_s, cpu_s : float
        Wall and CPU time of making the whole scene, s.
    """

    index: int
    seed: int
    rgb: np.ndarray
    depth: np.ndarray
    labels: np.ndarray
    intrinsics: np.ndarray
    camera_to_world: np.ndarray
    near: float
    far: float
    table_z: float
    items: list[dict]
    vertices: list[np.ndarray]
    triangles: list[np.ndarray]
    simulated_s: float
    final_speed: float
    wall_s: float
    cpu_s: float


def generate_pile_scene(config: PileConfig, seed: int, index: int) -> PileScene:
    """Simulate and render scene ``index`` of the dataset seeded ``seed``.

    Parameters
    ----------
    config : PileConfig
    seed, index : int
        Non-negative; the scene depends on nothing else.

    Returns
    -------
    PileScene

    Raises
    ------
    robots.simulation.SimulationError
        If the pile's simulation diverges.
    """
    from robots.pile_view import PileRenderer
    from robots.scene import OVERHEAD_CAMERA

    start, start_cpu = time.perf_counter(), time.process_time()
    world = build_pile_world(config, seed, index)
    simulated = settle_pile_world(world, config)
    workcell, simulation, pile, items = world.workcell, world.simulation, world.pile, world.items
    model = simulation.model
    pile_spec = pile.spec
    width, height = config.image_size
    with PileRenderer(model, height, width) as renderer:
        view = renderer.render(simulation.data, OVERHEAD_CAMERA, pile)
    counts = np.bincount(view.labels.ravel(), minlength=len(items) + 1)
    described = [
        {
            "label": k + 1,
            "category": item.category,
            "look": asdict(item.look),
            "fabric": {
                "mass_per_area": item.fabric.mass_per_area,
                "friction": item.fabric.friction,
                "edge_length": item.fabric.edge_length,
            },
            "visible_pixels": int(counts[k + 1]),
            "vertex_count": int(len(garment.rest_vertices)),
        }
        for k, (item, garment) in enumerate(zip(items, pile_spec.garments, strict=True))
    ]
    return PileScene(
        index=index,
        seed=seed,
        rgb=view.rgb,
        depth=view.depth,
        labels=view.labels,
        intrinsics=view.camera.intrinsics,
        camera_to_world=view.camera.pose,
        near=view.camera.near,
        far=view.camera.far,
        table_z=workcell.table.top_z,
        items=described,
        vertices=pile.vertices(),
        triangles=[garment.triangles for garment in pile_spec.garments],
        simulated_s=simulated,
        final_speed=pile.max_speed(),
        wall_s=time.perf_counter() - start,
        cpu_s=time.process_time() - start_cpu,
    )
