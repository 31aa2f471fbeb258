"""A garment hanging from a grasped point, seen by side cameras: the sorting study's capture.

The laundry-sorting study lifts one item, lets it hang from the gripper, takes a frontal
silhouette with a side-facing camera, turns the gripper 90 deg about the vertical for a side
silhouette, then drops the item and re-grasps it at another point, ten times (20 silhouettes).

Here the gripper is the garment's world-anchored drag constraint
(:meth:`robots.cloth_runtime.Cloth.pin_vertex`): one vertex is pinned, the pin is carried up to
the hanging point and the cloth swings to rest. A point pin carries no torque, so turning it
would not turn the cloth; the 90 deg turn is therefore taken by a second camera at 90 deg
about the vertical through the hanging point (the same relative view). The rig is a bare
scene (a low table to drop onto, two cameras, lights), not the Baxter workcell: the capture
is about silhouettes, and the arm's motion is not simulated.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import mujoco
import numpy as np

from robots.checks import ArgumentValueError, as_generator
from robots.cloth_disturbances import settle
from robots.cloth_model import TABLE_TOP_GEOM, ClothGarment, Fabric, add_garment
from robots.cloth_runtime import Cloth
from robots.rendering import CameraRenderer

FRONT_CAMERA = "hang_front"
SIDE_CAMERA = "hang_side"


@dataclass(frozen=True)
class HangingRig:
    """Geometry of the capture scene, world frame, m.

    Attributes
    ----------
    table_half : float
        Half side of the square drop table (its top at z = 0).
    hang_height : float
        Height of the hanging point above the table (long enough for trousers by a corner).
    camera_distance : float
        Horizontal distance of both cameras from the vertical through the hanging point.
    camera_height : float
        Height of the cameras and of the point they look at.
    fovy : float
        Vertical field of view, degrees.
    image_size : int
        Square image side, pixels.
    release_height : float
        Height the item is lowered to before it is let go.
    """

    table_half: float = 0.8
    hang_height: float = 1.3
    camera_distance: float = 1.8
    camera_height: float = 0.75
    fovy: float = 45.0
    image_size: int = 128
    release_height: float = 0.15

    def __post_init__(self) -> None:
        for name in (
            "table_half",
            "hang_height",
            "release_height",
            "camera_distance",
            "camera_height",
            "fovy",
        ):
            if not getattr(self, name) > 0:
                raise ArgumentValueError(f"rig {name} must be positive, got {getattr(self, name)}")
        if self.image_size < 16:
            raise ArgumentValueError(
                f"image_size must be at least 16 pixels, got {self.image_size}"
            )

    @property
    def hang_point(self) -> np.ndarray:
        """World point the grasped vertex hangs from, m."""
        return np.array([0.0, 0.0, self.hang_height])


def hanging_spec(rig: HangingRig) -> mujoco.MjSpec:
    """The bare capture scene: a drop table (geom ``table_top``), two side cameras, lights.

    The front camera looks along +y, the side camera along -x, both horizontally at the
    vertical through :attr:`HangingRig.hang_point`.
    """
    spec = mujoco.MjSpec()
    spec.visual.global_.offwidth = max(rig.image_size, 640)
    spec.visual.global_.offheight = max(rig.image_size, 480)
    world = spec.worldbody
    world.add_geom(
        name=TABLE_TOP_GEOM,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[rig.table_half, rig.table_half, 0.02],
        pos=[0.0, 0.0, -0.02],
        rgba=[0.9, 0.9, 0.9, 1.0],
    )
    d, z = rig.camera_distance, rig.camera_height
    world.add_camera(name=FRONT_CAMERA, pos=[0.0, -d, z], xyaxes=[1, 0, 0, 0, 0, 1], fovy=rig.fovy)
    world.add_camera(name=SIDE_CAMERA, pos=[d, 0.0, z], xyaxes=[0, 1, 0, 0, 0, 1], fovy=rig.fovy)
    world.add_light(pos=[0.0, -d, 2.5], dir=[0.0, 0.6, -0.8], diffuse=[0.7, 0.7, 0.7])
    world.add_light(pos=[d, 0.0, 2.5], dir=[-0.6, 0.0, -0.8], diffuse=[0.5, 0.5, 0.5])
    return spec


def add_hanging_garment(
    spec: mujoco.MjSpec,
    outline_m: np.ndarray | Sequence[Sequence[float]],
    *,
    fabric: Fabric | None = None,
    name: str = "garment",
) -> ClothGarment:
    """Lay a garment flat on the rig's table, centred (no robot: no grasp bodies)."""
    return add_garment(
        spec,
        outline_m,
        position=(0.0, 0.0),
        fabric=fabric,
        name=name,
        grasp_bodies={},
        robot_contact=False,
    )


@dataclass(frozen=True)
class HangingView:
    """One grasp's two views.

    Attributes
    ----------
    vertex : int
        The grasped mesh vertex.
    front_mask, side_mask : np.ndarray of bool, shape (S, S)
        The garment's pixels seen by the front and the side camera.
    front_grey, side_grey : np.ndarray of uint8, shape (S, S)
        Grey images of the garment over a black background (for Canny edges).
    """

    vertex: int
    front_mask: np.ndarray
    side_mask: np.ndarray
    front_grey: np.ndarray
    side_grey: np.ndarray


@dataclass(frozen=True)
class CaptureTiming:
    """Simulated seconds of each phase of one grasp, s."""

    lift: float = 0.5
    hang: float = 1.0
    drop: float = 0.5
    steps_per_check: int = field(default=50)

    def __post_init__(self) -> None:
        for name in ("lift", "hang", "drop"):
            if not getattr(self, name) > 0:
                raise ArgumentValueError(
                    f"capture {name} time must be positive, got {getattr(self, name)}"
                )


def _view(
    renderer: CameraRenderer, data: mujoco.MjData, cloth: Cloth, camera: str
) -> tuple[np.ndarray, np.ndarray]:
    import cv2

    mask = cloth.mask_from_segmentation(renderer.objects(data, camera))
    grey = cv2.cvtColor(renderer.rgb(data, camera), cv2.COLOR_RGB2GRAY)
    return mask, np.where(mask, grey, 0).astype(np.uint8)


def _carry(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    cloth: Cloth,
    start: np.ndarray,
    end: np.ndarray,
    seconds: float,
    steps_per_check: int,
) -> None:
    """Move the pin in a straight line from `start` to `end` over `seconds`, stepping."""
    steps = max(int(round(seconds / model.opt.timestep)), 1)
    for k in range(1, steps + 1):
        cloth.move_pin(start + (end - start) * (k / steps))
        mujoco.mj_step(model, data)
        if k % steps_per_check == 0:
            cloth.check_finite()


def capture_hanging_views(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    cloth: Cloth,
    renderer: CameraRenderer,
    rig: HangingRig,
    *,
    grasps: int = 10,
    timing: CaptureTiming | None = None,
    rng: int | np.random.Generator,
) -> list[HangingView]:
    """Grasp, lift, hang, photograph from front and side, drop; `grasps` times.

    Each grasp pins a vertex not grasped before (drawn uniformly from the rest) where it lies,
    carries the pin in a straight line to the hanging point over ``timing.lift``, lets the
    cloth hang for ``timing.hang`` (less once it rests), renders both cameras, lowers it to
    ``rig.release_height`` over ``timing.drop``, lets go and lets it fall for ``timing.drop``
    (less once it rests): the next grasp starts from the crumpled state the drop left.

    Parameters
    ----------
    model, data : the compiled rig (:func:`hanging_spec` + :func:`add_hanging_garment`)
    cloth : Cloth
    renderer : CameraRenderer
        Over `model`, ``rig.image_size`` square.
    rig : HangingRig
    grasps : int
        Grasps (2 views each), at most the garment's vertex count.
    timing : CaptureTiming, optional
    rng : int or numpy.random.Generator

    Returns
    -------
    list of HangingView, length `grasps`

    Raises
    ------
    ValueError
        If `grasps` is not in 1..V, the renderer's size is not the rig's, or a view shows
        no cloth.
    robots.simulation.SimulationError
        If the simulation diverges.
    """
    timing = CaptureTiming() if timing is None else timing
    if not 1 <= grasps <= cloth.vertex_count:
        raise ArgumentValueError(f"grasps must be in 1..{cloth.vertex_count}, got {grasps}")
    if (renderer.height, renderer.width) != (rig.image_size, rig.image_size):
        raise ArgumentValueError(
            f"renderer is {renderer.width} x {renderer.height}, the rig {rig.image_size} square"
        )
    rng = as_generator(rng, name="capture_hanging_views")
    vertices = rng.choice(cloth.vertex_count, size=grasps, replace=False)
    views = []
    for vertex in vertices:
        start = cloth.vertices()[vertex].copy()
        cloth.pin_vertex(int(vertex), start)
        _carry(model, data, cloth, start, rig.hang_point, timing.lift, timing.steps_per_check)
        settle((model, data), timing.hang, cloth=cloth)
        front_mask, front_grey = _view(renderer, data, cloth, FRONT_CAMERA)
        side_mask, side_grey = _view(renderer, data, cloth, SIDE_CAMERA)
        if not front_mask.any() or not side_mask.any():
            raise ArgumentValueError(
                f"grasp at vertex {vertex}: a camera sees no cloth (check the rig)"
            )
        views.append(
            HangingView(
                vertex=int(vertex),
                front_mask=front_mask,
                side_mask=side_mask,
                front_grey=front_grey,
                side_grey=side_grey,
            )
        )
        # lower the item to just above the table before letting go, as the arm would
        low = np.array([0.0, 0.0, rig.release_height])
        _carry(model, data, cloth, rig.hang_point, low, timing.drop, timing.steps_per_check)
        cloth.unpin()
        settle((model, data), timing.drop, cloth=cloth)
    return views


@dataclass(frozen=True)
class BobbingPolicy:
    """Bobbing: lower to just above the estimated height, close, lift, check, go lower.

    The study's pick from a pile closes the gripper a little above the top item's estimated
    height (stereo depth is noisy on cloth), lifts, checks whether something came up, and on
    an empty grasp descends a little further. This is the policy only; wiring it to a pile
    pick in simulation is not done here.

    Attributes
    ----------
    clearance : float
        First closing height above the estimated surface, m.
    step : float
        How much further each retry descends, m.
    retries : int
        Attempts in all.
    floor : float
        Lowest closing height allowed, m (the table or the cart's floor, plus the fingers).
    """

    clearance: float = 0.02
    step: float = 0.01
    retries: int = 4
    floor: float = 0.0

    def __post_init__(self) -> None:
        if self.clearance < 0 or self.step <= 0 or self.retries < 1:
            raise ArgumentValueError(
                f"bobbing needs clearance >= 0, step > 0 and retries >= 1; got {self.clearance}, "
                f"{self.step}, {self.retries}"
            )


def bobbing_heights(surface_z: float, policy: BobbingPolicy) -> np.ndarray:
    """Closing heights to try, descending, m: ``surface_z + clearance - k step``, above floor.

    Parameters
    ----------
    surface_z : float
        Estimated height of the item's top at the grasp point, world z, m.
    policy : BobbingPolicy

    Returns
    -------
    np.ndarray of float64, shape (n,), 1 <= n <= retries
        Strictly decreasing; tries that would go below ``policy.floor`` are left out.

    Raises
    ------
    ValueError
        If `surface_z` is not finite, or even the first try is below the floor.
    """
    if not np.isfinite(surface_z):
        raise ArgumentValueError(f"surface height must be finite, got {surface_z}")
    heights = surface_z + policy.clearance - policy.step * np.arange(policy.retries)
    heights = heights[heights >= policy.floor]
    if len(heights) == 0:
        raise ArgumentValueError(
            f"the first closing height {surface_z + policy.clearance:.3f} m is below the floor "
            f"{policy.floor:.3f} m"
        )
    return heights
