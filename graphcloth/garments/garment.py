"""Posed, deformed and rendered synthetic garments."""

from dataclasses import dataclass

import numpy as np

from robots.checks import ArgumentTypeError, ArgumentValueError, check_number

from ..randomness import as_generator
from .deform import sample_deformation
from .pose import apply_pose, sample_pose
from .render import check_image_size, render_garment
from .shape import GarmentShape, sample_shape


@dataclass(frozen=True, eq=False)
class Garment:
    """A synthetic garment lying in an image.

    Attributes
    ----------
    category : str
    shape : GarmentShape
        The canonical, un-deformed shape in metres.
    outline : (N, 2) float64
        Pixel (x, y) polygon, vertex for vertex the shape's outline deformed and posed; the
        same orientation as the shape (positive shoelace area with y down).
    keypoints : dict of str -> (2,) float64
        Pixel (x, y) of the shape's keypoints, each an outline vertex.
    mask : (H, W) bool
        The filled outline.
    image : (H, W, 3) uint8
        RGB rendering.
    image_size : (width, height), pixels
    pixels_per_metre : float
        Scale of `pose`.
    pose : (3, 3) float64
        Affine map from homogeneous metres of the *deformed* shape to pixels:
        ``outline = deformed_outline_m @ pose[:2, :2].T + pose[:2, 2]``.
    """

    category: str
    shape: GarmentShape
    outline: np.ndarray
    keypoints: dict[str, np.ndarray]
    mask: np.ndarray
    image: np.ndarray
    image_size: tuple[int, int]
    pixels_per_metre: float
    pose: np.ndarray


def sample_garment(
    category: str,
    *,
    rng: int | np.random.Generator,
    image_size: tuple[int, int] = (160, 160),
    fill: float = 0.75,
    deform: bool = True,
    background: str | tuple[int, int, int] | np.ndarray | None = None,
    max_rotation_deg: float = 15.0,
) -> Garment:
    """Sample a garment of `category`, posed in an image, with its mask and rendering.

    Parameters
    ----------
    category : str
        One of :data:`~graphcloth.garments.CATEGORIES`.
    rng : int or numpy.random.Generator
        The same integer seed gives the same garment, bit for bit; a Generator is advanced.
        With an integer, ``.shape`` equals ``sample_shape(category, rng=rng)``.
    image_size : (width, height)
        Pixels, each at least 16.
    fill : float in (0, 1]
        Share of the image (inside a margin of 3 % of its shorter side) spanned by the
        garment's bounding box along its tighter axis.
    deform : bool
        Apply a mild smooth non-rigid deformation (strain below 12 %).
    background : see :func:`render_garment`
    max_rotation_deg : float in [0, 180]
        Rotation drawn uniformly in [-max_rotation_deg, max_rotation_deg], degrees.

    Returns
    -------
    Garment

    Raises
    ------
    robots.checks.ArgumentValueError
        Unknown category, bad image size, `fill` outside (0, 1], bad rotation or background,
        negative seed.
    robots.checks.ArgumentTypeError
        `rng` is neither an integer nor a Generator.
    """
    image_size = check_image_size(image_size)
    if isinstance(fill, bool) or not (isinstance(fill, float | int) and 0.0 < fill <= 1.0):
        raise ArgumentValueError(f"fill must be a number in (0, 1], got {fill!r}")
    check_number(max_rotation_deg, "max_rotation_deg", minimum=0.0, maximum=180.0)
    if not isinstance(deform, bool):
        raise ArgumentTypeError(f"deform must be a bool, got {deform!r}")
    rng = as_generator(rng, name="sample_garment")
    shape = sample_shape(category, rng=rng)
    outline_m = shape.outline
    if deform:
        extent = float(np.max(np.ptp(outline_m, axis=0)))
        outline_m = sample_deformation(extent, rng=rng)(outline_m)
    pose = sample_pose(outline_m, image_size, rng=rng, fill=fill, max_rotation_deg=max_rotation_deg)
    outline = apply_pose(outline_m, pose)
    # Keypoints are outline vertices: take them from the posed outline, exactly on it.
    vertex = {name: _vertex_index(shape.outline, xy) for name, xy in shape.keypoints.items()}
    keypoints = {name: outline[i].copy() for name, i in vertex.items()}
    rendering = render_garment(outline, image_size, rng=rng, background=background)
    return Garment(
        category=category,
        shape=shape,
        outline=outline,
        keypoints=keypoints,
        mask=rendering.mask,
        image=rendering.image,
        image_size=image_size,
        pixels_per_metre=float(np.sqrt(abs(np.linalg.det(pose[:2, :2])))),
        pose=pose,
    )


def _vertex_index(outline: np.ndarray, xy: np.ndarray) -> int:
    return int(np.argmin(np.sum((outline - xy) ** 2, axis=1)))
