"""A parallel gripper closing on a pile: it holds whatever cloth lies between its fingers.

:meth:`robots.cloth.Cloth.grasp` attaches the vertices of one garment near the grasp point,
so in a pile every grasp would take exactly the intended item. A real parallel gripper closes
over what lies between its fingers: :func:`close_gripper` holds **every** item of a
:class:`~robots.pile.Pile` whose surface (points spread over its triangles) lies inside the
finger volume within ``depth`` of the highest cloth in it (the layers the pads squeeze; the
layers under them slide out), by the corners of the squeezed triangles. A grasp
across two items lifts both (a double grasp), one placed on the wrong item lifts that one,
and one closed above the cloth holds nothing (an empty grasp). The held vertices are attached
with the grasp equalities that :func:`robots.pile.add_pile` declared per item and arm, as
:class:`~robots.cloth.Cloth` attaches its own; :meth:`Cloth.release` (or
:func:`open_gripper`) lets go.

Baxter's gripper geometry (:data:`BAXTER_GRIPPER`, from the URDF of example-robot-data)
---------------------------------------------------------------------------------------
- fingertip pads: boxes 0.042 m wide (across the finger face, grasp-frame x), 0.0065 m thick
  and 0.037 m long (along the approach, grasp-frame z), centred on the grasp point
  (:data:`robots.baxter.GRASP_POINT_BEHIND_ENDPOINT` behind the endpoint);
- each finger slides 0 .. :data:`robots.baxter.FINGER_OPEN` = 0.020833 m; closed, the pads'
  inner faces are 0.019 m apart (pad centres 0.01275 m off the axis, less half their
  thickness), so open they are 0.019 + 2 x 0.020833 = 0.0607 m apart (grasp-frame y).

The finger volume is the box between the open pads: |x| <= 0.021, |y| <= 0.0303 and
|z| <= 0.0185 m in the grasp frame (z out of the gripper, y the closing direction).

What a pinch into cloth holds (``depth=None``)
----------------------------------------------
The pile's cloth does not collide with the robot (:func:`robots.pile.add_pile`), so the open
fingers descend into the pile to wherever the motion puts them, and their lower ends (the
fingertips, ``pad_length / 2`` below the grasp frame) end up at the height the descent chose.
Closing, the pads sweep the 6 cm between them and gather every layer that reaches above the
fingertips; the cloth below them is not touched. A simulated cloth layer is a mesh with a
collision radius ``r`` (:attr:`robots.cloth.Fabric.radius`, 3 mm) on either side, and the
renderer draws it with that thickness: the depth camera sees a layer's top at its mesh plus
``r`` (measured +3.0 mm). Two layers in contact lie ``2 r`` apart (mesh to mesh), so under a
seen top surface at height ``h`` the next layer reaches at most ``h - 2 r``. Fingertips at
``h - p`` hold the top layer for ``p > 0`` and the one under it too for ``p >= 2 r``:
:func:`fingertip_depth` takes the middle of that window, ``p = r`` (half the spacing), which
leaves ``r`` either side for the error of the seen height. By hand: two layers in contact,
meshes 6 mm apart, the top one seen at ``h``; fingertips 3 mm into it are at ``h - 3`` mm,
the top of the lower layer at ``h - 6`` mm, so one item is held
(``tests/test_robots_pile_grasp.py``). Where the cloth is not flat, which descent holds one
item depends on everything under the pads: :mod:`graphcloth.pipeline.bin_pinch` chooses it
from the depth image.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from robots.baxter_joints import FINGER_OPEN, check_arm
from robots.checks import ArgumentValueError, StateError
from robots.pile import Pile

__all__ = [
    "BAXTER_GRIPPER",
    "GripperGeometry",
    "PileGrasp",
    "close_gripper",
    "fingers_volume",
    "fingertip_depth",
    "open_gripper",
    "surface_points",
]


@dataclass(frozen=True)
class GripperGeometry:
    """The part of a parallel gripper that closes on cloth, in its grasp frame.

    Attributes
    ----------
    opening : float
        Distance between the open fingertip pads' inner faces (grasp-frame y), m (> 0).
    pad_width : float
        Pad size across the finger face (grasp-frame x), m (> 0).
    pad_length : float
        Pad size along the approach (grasp-frame z), centred on the grasp point, m (> 0).
    """

    opening: float
    pad_width: float
    pad_length: float

    def __post_init__(self) -> None:
        for name in ("opening", "pad_width", "pad_length"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0.0):
                raise ArgumentValueError(f"gripper {name} must be positive, got {value}")


#: Closed gap between Baxter's fingertip pads (URDF ``l_gripper_*_finger_tip`` boxes), m.
BAXTER_CLOSED_GAP = 0.019
#: Baxter's electric gripper with the URDF's fingers, fully open.
BAXTER_GRIPPER = GripperGeometry(
    opening=BAXTER_CLOSED_GAP + 2.0 * FINGER_OPEN, pad_width=0.042, pad_length=0.037
)


def fingers_volume(
    points: np.ndarray,
    site_pose: np.ndarray,
    geometry: GripperGeometry = BAXTER_GRIPPER,
    *,
    margin: float = 0.0,
) -> np.ndarray:
    """Which points lie between the open fingertip pads (or within ``margin`` of that box).

    Parameters
    ----------
    points : np.ndarray, shape (N, 3)
        World points, m.
    site_pose : np.ndarray, shape (4, 4)
        World pose of the grasp frame (z out of the gripper, y the closing direction).
    geometry : GripperGeometry
    margin : float
        Grow the box by this much on every side, m (>= 0): a cloth vertex stands for a layer
        of the cloth's radius about it, which the pads reach before its centre.

    Returns
    -------
    np.ndarray of bool, shape (N,)
    """
    if not (np.isfinite(margin) and margin >= 0.0):
        raise ArgumentValueError(f"margin must be >= 0, got {margin}")
    pose = _check_pose(site_pose)
    array = np.asarray(points, dtype=float)
    if array.ndim != 2 or array.shape[1] != 3:
        raise ArgumentValueError(f"points must have shape (N, 3), got {array.shape}")
    local = (array - pose[:3, 3]) @ pose[:3, :3]
    half = np.array([geometry.pad_width, geometry.opening, geometry.pad_length]) / 2.0 + margin
    return np.all(np.abs(local) <= half, axis=1)


def fingertip_depth(layer_spacing: float) -> float:
    """How far below a seen top surface the fingertips go to pinch that layer alone, m.

    The top layer is held for any depth above 0 and the next layer under it from
    ``layer_spacing`` on (the drop between the two layers' tops); this is the middle of that
    window, which leaves half the spacing either side for the error of the seen height
    (module docstring). For the simulated cloth, layers in contact lie ``2 r`` apart
    (:attr:`robots.cloth.Fabric.radius` ``r`` = 3 mm): 3 mm.

    Parameters
    ----------
    layer_spacing : float
        Smallest vertical distance between two stacked layers' tops, m (> 0).

    Returns
    -------
    float
        ``layer_spacing / 2``, m.
    """
    if not (np.isfinite(layer_spacing) and layer_spacing > 0.0):
        raise ArgumentValueError(f"layer spacing must be positive, got {layer_spacing}")
    return 0.5 * float(layer_spacing)


@dataclass(frozen=True)
class PileGrasp:
    """What one closing of the gripper holds.

    Attributes
    ----------
    arm : str
    items : tuple of int
        Items held (0-based, in the pile's order): empty for an empty grasp, two or more for a
        double grasp.
    vertices : dict of int -> tuple of int
        Held vertex ids per held item (the corners of the triangles squeezed between the
        pads), nearest the grasp point first.
    between : tuple of int
        Items with any vertex in the finger volume (held or under the squeezed layers).
    top_z : float or None
        Height of the highest cloth vertex in the finger volume, m (None: none there).
    """

    arm: str
    items: tuple[int, ...]
    vertices: dict[int, tuple[int, ...]]
    between: tuple[int, ...]
    top_z: float | None

    @property
    def empty(self) -> bool:
        """Nothing was held."""
        return not self.items

    @property
    def double(self) -> bool:
        """More than one item was held."""
        return len(self.items) > 1

    def to_json(self) -> dict:
        return {
            "arm": self.arm,
            "items": list(self.items),
            "vertices": {str(k): list(v) for k, v in self.vertices.items()},
            "between": list(self.between),
            "top_z": self.top_z,
        }


def _check_pose(site_pose: np.ndarray) -> np.ndarray:
    pose = np.asarray(site_pose, dtype=float)
    if pose.shape != (4, 4) or not np.all(np.isfinite(pose)):
        raise ArgumentValueError(
            f"site pose must be a finite (4, 4) matrix, got shape {pose.shape}"
        )
    return pose


def close_gripper(
    pile: Pile,
    arm: str,
    site_pose: np.ndarray,
    *,
    geometry: GripperGeometry = BAXTER_GRIPPER,
    depth: float | None = 0.012,
    cloth_radius: float = 0.003,
) -> PileGrasp:
    """Close a gripper on a pile: hold every item's cloth squeezed between the fingertip pads.

    Parameters
    ----------
    pile : Pile
        Built with a robot in the scene (its items declare grasp equalities for ``arm``).
    arm : str
        ``"left"`` or ``"right"``.
    site_pose : np.ndarray, shape (4, 4)
        World pose of the grasp frame as the fingers close
        (``Simulation.site_pose(grasp_site_name(arm))``).
    geometry : GripperGeometry
        Default :data:`BAXTER_GRIPPER`.
    depth : float or None
        The pads hold the vertices within this height below the highest cloth vertex in the
        finger volume, m (> 0): the layers they squeeze. ``None``: every layer that reaches
        above the fingertips is held (a vertex at most ``cloth_radius`` below the pads' lower
        ends), so the depth held is the one the descent put the fingertips at
        (:func:`fingertip_depth` for the descent that pinches one layer).
    cloth_radius : float
        Half the cloth's thickness (:attr:`robots.cloth.Fabric.radius`), m: a vertex is
        between the pads when its layer reaches into the finger volume.

    Returns
    -------
    PileGrasp

    Raises
    ------
    ValueError
        Unknown arm, bad pose or depth, an item without grasp equalities for ``arm``, or the
        arm already holds cloth.
    """
    check_arm(arm)
    pose = _check_pose(site_pose)
    if depth is not None and not (np.isfinite(depth) and depth > 0.0):
        raise ArgumentValueError(f"grasp depth must be positive or None, got {depth}")
    model, data = pile.model, pile.data
    slots = []
    for k, cloth in enumerate(pile.clothes):
        names = cloth.garment.grasp_equalities.get(arm)
        if not names:
            raise ArgumentValueError(f"pile item {k} has no grasp constraints for the {arm} arm")
        if cloth.grasped(arm):
            raise StateError(f"the {arm} arm already holds pile item {k}; release it first")
        slots.append(
            np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, n) for n in names])
        )
    positions = pile.vertices()
    # the cloth between the pads is its surface, not only its vertices (a mesh edge can be
    # longer than the pads are wide): points spread over every triangle stand for it
    surfaces = [
        surface_points(p, cloth.garment.triangles)
        for p, cloth in zip(positions, pile.clothes, strict=True)
    ]
    inside = [fingers_volume(points, pose, geometry, margin=cloth_radius) for points, _ in surfaces]
    between = tuple(k for k, mask in enumerate(inside) if mask.any())
    if not between:
        return PileGrasp(arm, (), {}, (), None)
    top_z = max(float(surfaces[k][0][inside[k], 2].max()) for k in between)
    mujoco.mj_kinematics(model, data)
    held: dict[int, tuple[int, ...]] = {}
    for k in between:
        points, corners = surfaces[k]
        squeezed = inside[k] if depth is None else inside[k] & (points[:, 2] >= top_z - depth)
        if not squeezed.any():
            continue
        # the vertices of the squeezed triangles, nearest the grasp point first
        candidates = np.unique(corners[squeezed])
        distance = np.linalg.norm(positions[k][candidates] - pose[:3, 3], axis=1)
        chosen = candidates[np.argsort(distance, kind="stable")][: len(slots[k])]
        body_ids = pile.clothes[k].body_ids
        for equality, vertex in zip(slots[k], chosen, strict=False):
            gripper = int(model.eq_obj1id[equality])
            rotation = data.xmat[gripper].reshape(3, 3)
            anchor = rotation.T @ (positions[k][vertex] - data.xpos[gripper])
            model.eq_obj2id[equality] = body_ids[vertex]
            model.eq_data[equality, :6] = np.concatenate([anchor, np.zeros(3)])
            data.eq_active[equality] = 1
        held[k] = tuple(int(v) for v in chosen)
    return PileGrasp(arm, tuple(sorted(held)), held, between, top_z)


#: Barycentric weights (S, 3) of the points spread over each triangle: a grid of 17 per side,
#: so that on a 5 cm mesh edge they lie 3.1 mm apart, about the cloth's radius (the margin
#: by which a point reaches the pads): the surface has no gap the pads could close on
#: unseen (5 per side, 1.25 cm apart, missed a layer at the pads' edge).
_GRID = 17
_WEIGHTS = np.array(
    [(i, j, _GRID - 1 - i - j) for i in range(_GRID) for j in range(_GRID - i)], dtype=float
) / (_GRID - 1)


def surface_points(vertices: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points spread evenly over every triangle of a cloth: the surface the pads close on.

    Mesh edges are longer than Baxter's pads are wide, so the vertices alone would let the
    pads close on a gap between them.

    Parameters
    ----------
    vertices : np.ndarray, shape (V, 3)
        The cloth's vertex positions, m.
    triangles : np.ndarray, shape (T, 3)
        Vertex ids of each triangle.

    Returns
    -------
    points : np.ndarray, shape (T * S, 3)
        Points on the triangles, m (S per triangle, a barycentric grid).
    corners : np.ndarray, shape (T * S, 3)
        Per point, its triangle's vertex ids.
    """
    corners = np.asarray(triangles, dtype=int)
    points = np.einsum("sc,tcd->tsd", _WEIGHTS, vertices[corners]).reshape(-1, 3)
    return points, np.repeat(corners, len(_WEIGHTS), axis=0)


def open_gripper(pile: Pile, arm: str) -> tuple[int, ...]:
    """Let go of every item the arm holds; returns the items that were held."""
    check_arm(arm)
    released = []
    for k, cloth in enumerate(pile.clothes):
        if cloth.release(arm):
            released.append(k)
    return tuple(released)
