"""RGB rendering of a garment outline: fabric colour and texture, shadow, table or backdrop."""

from dataclasses import dataclass

import cv2
import numpy as np

from graphcloth.randomness import as_generator
from robots.checks import ArgumentValueError, check_integer
from robots.geometry import signed_area

BACKGROUNDS = ("table", "plain")
TEXTURES = ("plain", "stripes", "checks", "noise")

# CIE Lab distances (Delta E 1976) between the garment's colours and the mean background.
_FAR_COLOUR_DELTA_E = 40.0
_CLOSE_COLOUR_DELTA_E = (14.0, 30.0)
_SUBPIXEL_BITS = 4


def fill_mask(outline_px: np.ndarray, image_size: tuple[int, int]) -> np.ndarray:
    """Filled polygon mask, bool (H, W), with sub-pixel vertex precision (cv2.fillPoly).

    fillPoly also fills the pixels its edges pass through, which grows the area by about
    half the perimeter; the outline is first moved half a pixel inwards, so that the mask
    is about the pixels whose centres lie inside the outline. Background pixels enclosed
    by the filled polygon (a pixel left out at the apex of a thin notch, touching the
    outside only diagonally) are filled too, so that the mask has no hole: 8-connected
    skeletonization would otherwise see a loop there.
    """
    width, height = image_size
    # One pixel of padding all round, so that the flood fill reaches all the outside.
    canvas = np.zeros((height + 2, width + 2), dtype=np.uint8)
    outline_px = np.asarray(outline_px, dtype=np.float64)
    inset = _inset(outline_px, 0.5 if signed_area(outline_px) > 0 else -0.5)
    points = np.rint((inset + 1.0) * (1 << _SUBPIXEL_BITS)).astype(np.int32)
    cv2.fillPoly(canvas, [points], 1, lineType=cv2.LINE_8, shift=_SUBPIXEL_BITS)
    outside = np.zeros((height + 4, width + 4), dtype=np.uint8)
    cv2.floodFill(canvas, outside, (0, 0), 2, flags=4)
    return canvas[1:-1, 1:-1] != 2


def _inset(polygon: np.ndarray, distance: float) -> np.ndarray:
    """Move each vertex `distance` along its normal, inwards for a positively oriented polygon."""
    edges = np.roll(polygon, -1, axis=0) - polygon
    # With positive orientation the interior lies to the left of each edge: (-dy, dx).
    normals = np.column_stack([-edges[:, 1], edges[:, 0]])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
    vertex_normals = normals + np.roll(normals, 1, axis=0)
    vertex_normals /= np.maximum(np.linalg.norm(vertex_normals, axis=1, keepdims=True), 1e-12)
    return polygon + distance * vertex_normals


@dataclass(frozen=True, eq=False)
class Rendering:
    """A rendered garment: the RGB image and the garment's mask.

    Attributes
    ----------
    image : (H, W, 3) uint8
        RGB.
    mask : (H, W) bool
        The filled outline.
    """

    image: np.ndarray
    mask: np.ndarray


def render_garment(
    outline_px: np.ndarray,
    image_size: tuple[int, int],
    *,
    rng: int | np.random.Generator,
    background: str | tuple[int, int, int] | np.ndarray | None = None,
    texture: str | None = None,
    close_colour_probability: float = 0.15,
) -> Rendering:
    """Render a garment lying on a table or a plain backdrop, seen from above.

    Parameters
    ----------
    outline_px : (N, 2) float array
        Garment polygon in pixels (x, y), pixel centres at integer coordinates.
    image_size : (width, height)
        Image size in pixels.
    rng : int or numpy.random.Generator
        Source of every random choice (colours, texture, shadow, background): a seed, or a
        Generator that is advanced.
    background : {"table", "plain"}, (r, g, b) or (H, W, 3) uint8 array, optional
        A kind of background to sample, a plain RGB colour, or an RGB image to lie the
        garment on. None picks a kind at random.
    texture : {"plain", "stripes", "checks", "noise"}, optional
        Fabric pattern; None picks one at random.
    close_colour_probability : float
        Chance that the fabric's colour is close to the background's (Delta E 14-30 in CIE
        Lab instead of at least 40), still separable.

    Returns
    -------
    Rendering
        ``image`` (H, W, 3) uint8 RGB and ``mask`` (H, W) bool, the filled outline.
    """
    width, height = check_image_size(image_size)
    outline_px = np.asarray(outline_px, dtype=np.float64)
    if outline_px.ndim != 2 or outline_px.shape[1] != 2 or len(outline_px) < 3:
        raise ArgumentValueError(f"outline_px must have shape (N >= 3, 2), got {outline_px.shape}")
    if not np.all(np.isfinite(outline_px)):
        raise ArgumentValueError("outline_px contains non-finite coordinates")
    if texture is not None and texture not in TEXTURES:
        raise ArgumentValueError(
            f"unknown texture {texture!r}; valid textures: {', '.join(TEXTURES)}"
        )
    if not 0.0 <= close_colour_probability <= 1.0:
        raise ArgumentValueError(
            f"close_colour_probability must be in [0, 1], got {close_colour_probability}"
        )
    rng = as_generator(rng, name="render_garment")
    mask = fill_mask(outline_px, image_size)
    scene = _background(background, (height, width), rng)
    close = rng.random() < close_colour_probability
    base, second = _fabric_colours(np.array(cv2.mean(scene)[:3]), close, rng)
    texture = texture if texture is not None else TEXTURES[rng.integers(len(TEXTURES))]
    # Fabric is computed only inside the garment's bounding box (plus the soft edge).
    x0, y0 = np.maximum(np.floor(outline_px.min(axis=0)).astype(int) - 2, 0)
    x1, y1 = np.minimum(np.ceil(outline_px.max(axis=0)).astype(int) + 3, [width, height])
    box = (slice(y0, y1), slice(x0, x1))
    box_mask = mask[box]
    weight = _pattern(texture, box_mask.shape, (height, width), rng)
    # Low-frequency shading (folds, uneven light) and a darker seam along the edge.
    shading = 1.0 + 0.08 * _smooth_noise(box_mask.shape, 4, rng)
    inner = cv2.erode(box_mask.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    shading[box_mask & ~inner] *= 0.85
    fabric = (base + weight[..., None] * (second - base)) * shading[..., None]
    scene = _cast_shadow(scene, mask, rng)
    alpha = cv2.GaussianBlur(box_mask.astype(np.float32), (3, 3), 0.6)[..., None]
    region = scene[box]
    region += alpha * (fabric - region)
    scene += 2.0 * rng.standard_normal((height, width, 1), dtype=np.float32)
    return Rendering(np.clip(scene, 0.0, 255.0, out=scene).astype(np.uint8), mask)


#: Largest side, pixels, of a synthetic garment image.
MAX_IMAGE_SIDE = 4096


def check_image_size(image_size: tuple[int, int]) -> tuple[int, int]:
    """Validate an image size (width, height), each an integer in [16, :data:`MAX_IMAGE_SIDE`]
    pixels (a synthetic image larger than that is a mistake, not a request for gigabytes)."""
    try:
        width, height = image_size
    except (TypeError, ValueError):
        raise ArgumentValueError(
            f"image_size must be (width, height), got {image_size!r}"
        ) from None
    for name, value in (("width", width), ("height", height)):
        if isinstance(value, bool) or not isinstance(value, int | np.integer):
            raise ArgumentValueError(
                f"image_size {name} must be an integer >= 16 pixels, got {value!r}"
            )
        check_integer(value, f"image_size {name}", minimum=16, maximum=MAX_IMAGE_SIDE)
    return int(width), int(height)


def _background(
    background: str | tuple[int, int, int] | np.ndarray | None,
    shape: tuple[int, int],
    rng: np.random.Generator,
) -> np.ndarray:
    """Background image as float32 (H, W, 3) RGB in [0, 255]."""
    if isinstance(background, np.ndarray) and background.ndim == 3:
        if background.shape != (*shape, 3) or background.dtype != np.uint8:
            raise ArgumentValueError(
                f"background image must be uint8 with shape {(*shape, 3)}, got "
                f"{background.dtype} {background.shape}"
            )
        return background.astype(np.float32)
    if background is None:
        background = BACKGROUNDS[rng.integers(len(BACKGROUNDS))]
    if isinstance(background, str):
        if background not in BACKGROUNDS:
            raise ArgumentValueError(
                f"unknown background {background!r}; valid: {', '.join(BACKGROUNDS)}, an RGB "
                "colour or an (H, W, 3) uint8 image"
            )
        return _table(shape, rng) if background == "table" else _backdrop(shape, rng)
    colour = np.asarray(background)
    if colour.shape != (3,) or not np.all((colour >= 0) & (colour <= 255)):
        raise ArgumentValueError(
            f"background colour must be 3 values in [0, 255], got {background!r}"
        )
    return np.broadcast_to(colour.astype(np.float32), (*shape, 3)).copy()


def _table(shape: tuple[int, int], rng: np.random.Generator) -> np.ndarray:
    """A wooden table top: warm base colour with wavy grain along a random direction."""
    hsv = np.array([[[rng.uniform(8, 20), rng.uniform(90, 170), rng.uniform(90, 215)]]])
    colour = cv2.cvtColor(hsv.astype(np.uint8), cv2.COLOR_HSV2RGB).reshape(3).astype(np.float32)
    angle = rng.uniform(0, np.pi)
    across = _plane(shape, -np.sin(angle), np.cos(angle))
    period = rng.uniform(0.03, 0.06) * max(shape)
    wobble = 0.6 * period * _smooth_noise(shape, 3, rng)
    grain = np.sin(2 * np.pi * (across + wobble) / period)
    shade = 1.0 + 0.07 * grain + 0.05 * _smooth_noise(shape, 5, rng)
    return colour * shade[..., None]


def _backdrop(shape: tuple[int, int], rng: np.random.Generator) -> np.ndarray:
    """A plain backdrop: one colour with a gentle light gradient."""
    height, width = shape
    hsv = np.array([[[rng.uniform(0, 180), rng.uniform(0, 120), rng.uniform(40, 240)]]])
    colour = cv2.cvtColor(hsv.astype(np.uint8), cv2.COLOR_HSV2RGB).reshape(3).astype(np.float32)
    direction = rng.normal(size=2)
    direction /= np.linalg.norm(direction)
    ramp = _plane((height, width), direction[0] / width, direction[1] / height)
    ramp -= 0.5 * (direction[0] + direction[1])
    return colour * (1.0 + 0.12 * ramp)[..., None]


def _fabric_colours(
    reference: np.ndarray, close: bool, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Two fabric colours (float32 RGB), both far from, or both close to, `reference`."""
    n = 64
    ref_lab = _to_lab(reference[None])[0]
    if close:
        direction = rng.normal(size=(n, 3))
        direction /= np.linalg.norm(direction, axis=1, keepdims=True)
        lab = ref_lab + direction * rng.uniform(*_CLOSE_COLOUR_DELTA_E, (n, 1))
        lab[:, 0] = np.clip(lab[:, 0], 5.0, 95.0)
        rgb = np.clip(cv2.cvtColor(lab[None].astype(np.float32), cv2.COLOR_Lab2RGB)[0], 0, 1)
        rgb = rgb * 255.0
    else:
        hsv = np.column_stack(
            [
                rng.uniform(0, 180, n),
                rng.uniform(0, 255, n) ** 0.8 * 255**0.2,
                rng.uniform(30, 250, n),
            ]
        )
        rgb = cv2.cvtColor(hsv[None].astype(np.uint8), cv2.COLOR_HSV2RGB)[0].astype(np.float32)
    delta = np.linalg.norm(_to_lab(rgb) - ref_lab, axis=1)
    low, high = (
        (_CLOSE_COLOUR_DELTA_E[0] - 2, _CLOSE_COLOUR_DELTA_E[1] + 2)
        if close
        else (
            _FAR_COLOUR_DELTA_E,
            np.inf,
        )
    )
    ok = np.flatnonzero((delta >= low) & (delta <= high))
    if len(ok) < 2:
        # Few candidates passed (e.g. a mid-grey reference when asked for far colours):
        # fall back to the two most distant ones.
        ok = np.argsort(delta)[-2:]
    base = rgb[ok[0]]
    if close:
        # Two close colours on opposite sides of the background would average out to it:
        # take the second one nearest to the first.
        second = rgb[ok[1:][np.argmin(np.linalg.norm(rgb[ok[1:]] - base, axis=1))]]
    else:
        second = rgb[ok[1]]
    return base.copy(), second.copy()


def _to_lab(rgb: np.ndarray) -> np.ndarray:
    """(K, 3) RGB in [0, 255] -> (K, 3) CIE Lab."""
    return cv2.cvtColor((np.asarray(rgb, np.float32) / 255.0)[None], cv2.COLOR_RGB2Lab)[0]


def _pattern(
    texture: str, shape: tuple[int, int], image_shape: tuple[int, int], rng: np.random.Generator
) -> np.ndarray:
    """Weight of the second fabric colour per pixel, float32 `shape` in [0, 1].

    Pattern sizes scale with the whole image's `image_shape` (H, W).
    """
    if texture == "plain":
        return np.zeros(shape, np.float32)
    if texture == "noise":
        # Mottled (heather-like) fabric: the two colours blend, never fully separate.
        return np.clip(0.5 + 0.35 * _smooth_noise(shape, int(rng.integers(6, 14)), rng), 0, 1)
    angle = rng.uniform(0, np.pi)
    period = rng.uniform(0.03, 0.08) * min(image_shape)
    duty = rng.uniform(0.3, 0.6)

    def stripes(theta: float) -> np.ndarray:
        phase = _plane(shape, np.cos(theta) / period, np.sin(theta) / period)
        return (phase - np.floor(phase) < duty).astype(np.float32)

    weight = stripes(angle)
    if texture == "checks":
        weight = 0.5 * (weight + stripes(angle + np.pi / 2))
    # Soften the pattern's edges by about a pixel, as a camera would.
    return cv2.GaussianBlur(weight, (3, 3), 0.7)


def _plane(shape: tuple[int, int], x_coef: float, y_coef: float) -> np.ndarray:
    """float32 (H, W) array of ``x_coef * x + y_coef * y`` over pixel columns x and rows y."""
    height, width = shape
    x = np.arange(width, dtype=np.float32) * np.float32(x_coef)
    y = np.arange(height, dtype=np.float32) * np.float32(y_coef)
    return y[:, None] + x[None, :]


def _smooth_noise(shape: tuple[int, int], cells: int, rng: np.random.Generator) -> np.ndarray:
    """Smooth noise in about [-1, 1], float32 (H, W): a cells x cells grid upsampled."""
    height, width = shape
    grid = rng.uniform(-1.0, 1.0, (cells, cells)).astype(np.float32)
    return cv2.resize(grid, (width, height), interpolation=cv2.INTER_CUBIC)


def _cast_shadow(scene: np.ndarray, mask: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Darken the scene under a soft, offset copy of the garment's mask."""
    height, width = mask.shape
    size = min(height, width)
    dx, dy = rng.uniform(0.005, 0.025, 2) * size * rng.choice([-1.0, 1.0], 2)
    shift = np.float32([[1, 0, dx], [0, 1, dy]])
    shadow = cv2.warpAffine(mask.astype(np.float32), shift, (width, height))
    sigma = rng.uniform(0.008, 0.02) * size
    shadow = cv2.GaussianBlur(shadow, (0, 0), sigma)
    strength = rng.uniform(0.2, 0.45)
    return scene * (1.0 - strength * shadow)[..., None]
