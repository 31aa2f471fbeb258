"""Reading and writing images at the edge of the library (OpenCV's BGR stays inside here)."""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np
from PIL import Image, UnidentifiedImageError

from robots.checks import ArgumentTypeError, ArgumentValueError

__all__ = [
    "MAX_IMAGE_PIXELS",
    "ImageReadError",
    "OutputPathError",
    "check_output_path",
    "read_grey",
    "read_image",
    "read_pixels",
    "write_image",
]

#: Largest image read, in pixels (width x height), checked on the file's header before any
#: decoding: a small file can declare a huge image (a "decompression bomb").
MAX_IMAGE_PIXELS = 50_000_000

# Pillow modes of one 16-bit grey channel (PNG, TIFF); Pillow's own conversion to RGB clips
# them at 255 instead of scaling.
_WIDE_GREY_MODES = ("I;16", "I;16B", "I;16L", "I;16N", "I")


class ImageReadError(ValueError):
    """An image file is missing, empty, truncated, corrupt, too large or of a kind the reader
    does not take (the message names it)."""


class OutputPathError(OSError):
    """A path the library is asked to write cannot be written: its folder cannot be made, it
    is a folder, it is not writable, or the device is full (the message names the path)."""


def _open(path: str | Path) -> Image.Image:
    """Open an image file and check its declared size before anything is decoded."""
    if not isinstance(path, str | os.PathLike):
        raise ArgumentTypeError(f"an image path must be a str or a Path, got {path!r}")
    try:
        image = Image.open(path)
    except Image.DecompressionBombError as error:  # Pillow's own check, at twice its limit
        raise ImageReadError(
            f"{path} declares too large an image ({error}); the reader takes at most "
            f"{MAX_IMAGE_PIXELS} pixels (graphcloth.io.MAX_IMAGE_PIXELS)"
        ) from error
    except (OSError, UnidentifiedImageError, SyntaxError) as error:
        raise ImageReadError(f"cannot read an image from {path}: {error}") from error
    width, height = image.size
    if width * height > MAX_IMAGE_PIXELS or width < 1 or height < 1:
        image.close()
        raise ImageReadError(
            f"{path} declares a {width}x{height} image ({width * height} pixels); the reader "
            f"takes at most {MAX_IMAGE_PIXELS} pixels (graphcloth.io.MAX_IMAGE_PIXELS)"
        )
    return image


def _decoded(path: str | Path) -> Image.Image:
    """The image of ``path``, fully decoded (a truncated file fails here, where OpenCV would
    return a half-grey image)."""
    image = _open(path)
    try:
        image.load()
    except (OSError, SyntaxError, ValueError) as error:
        image.close()
        raise ImageReadError(f"cannot read an image from {path}: {error}") from error
    return image


def _alpha(image: Image.Image) -> np.ndarray | None:
    """The alpha channel as ``uint8`` ``(H, W)``, or ``None`` when the image has none."""
    if image.mode in ("LA", "La", "PA", "RGBA", "RGBa") or (
        image.mode == "P" and "transparency" in image.info
    ):
        return np.asarray(image.convert("RGBA"))[..., 3]
    return None


def _to_rgb(image: Image.Image, path: str | Path) -> np.ndarray:
    if image.mode in _WIDE_GREY_MODES:
        grey = np.asarray(image).astype(np.int64)
        if grey.min() < 0 or grey.max() > 65535:
            raise ImageReadError(f"{path}: 32-bit grey values outside 0..65535 are not an image")
        # 65535 -> 255, rounded: the full 16-bit range onto the 8-bit one.
        eight = ((grey * 255 + 32767) // 65535).astype(np.uint8)
        return np.repeat(eight[..., None], 3, axis=2)
    if image.mode == "F":
        raise ImageReadError(f"{path}: a floating-point image; expected 8- or 16-bit pixels")
    return np.asarray(image.convert("RGB"))


def read_pixels(path: str | Path) -> np.ndarray:
    """Read an image file as stored: ``(H, W)`` grey (or palette indices) or ``(H, W, C)``,
    ``uint8`` or wider.

    Raises :class:`ImageReadError` if it is unreadable or declares more than
    :data:`MAX_IMAGE_PIXELS` pixels.
    """
    with _decoded(path) as image:
        return np.asarray(image)


def read_image(path: str | Path) -> np.ndarray:
    """Read an image file as RGB ``uint8`` ``(H, W, 3)``.

    Grey, palette and CMYK images are converted; 16-bit grey is scaled to 8 bits (65535 ->
    255); an alpha channel that is opaque everywhere is dropped.

    Raises
    ------
    ImageReadError
        Unreadable, more than :data:`MAX_IMAGE_PIXELS` pixels, floating-point pixels, or
        transparent pixels (what lies under them is unknown: composite the image onto its
        background first).
    """
    with _decoded(path) as image:
        alpha = _alpha(image)
        if alpha is not None and (alpha < 255).any():
            raise ImageReadError(
                f"{path} has {int((alpha < 255).sum())} transparent pixels (alpha channel): "
                "an RGB image is needed; composite it onto its background first"
            )
        return _to_rgb(image, path)


def read_grey(path: str | Path) -> np.ndarray:
    """Read an image file as one ``(H, W)`` channel: grey as stored (16-bit kept), colour and
    palette images as their largest channel, and 0 wherever the image is fully transparent.

    Raises :class:`ImageReadError` as :func:`read_pixels` does.
    """
    with _decoded(path) as image:
        alpha = _alpha(image)
        if image.mode in _WIDE_GREY_MODES or image.mode in ("L", "1"):
            grey = np.asarray(image)
        elif image.mode == "F":
            raise ImageReadError(f"{path}: a floating-point image; expected 8- or 16-bit pixels")
        else:
            grey = np.asarray(image.convert("RGB")).max(axis=2)
    if alpha is not None:
        grey = np.where(alpha > 0, grey, 0)
    return grey


def check_output_path(path: str | Path, *, name: str, image: bool = False) -> Path:
    """``path`` as a :class:`~pathlib.Path` that can be written, its folder made if missing.

    Parameters
    ----------
    path
        The file to be written.
    name
        What it is (an option such as ``--viz``), for the messages.
    image
        The file is an image: its extension must be one OpenCV writes (``.png``, ``.jpg``...).

    Raises
    ------
    OutputPathError
        Its folder cannot be made (a file is in the way, no permission), it is a folder, or
        it or its folder is not writable.
    ArgumentValueError
        ``image`` and an extension no image writer knows.
    """
    if not isinstance(path, str | os.PathLike) or str(path) == "":
        raise ArgumentTypeError(f"{name} must be a file path, got {path!r}")
    path = Path(path)
    if image and not cv2.haveImageWriter(str(path)):
        raise ArgumentValueError(
            f"{name}: cannot write an image to {path}: unknown image extension "
            f"{path.suffix or '(none)'!r}; use .png, .jpg, .bmp or .tif"
        )
    if path.is_dir():
        raise OutputPathError(f"{name}: {path} is a folder, expected a file to write")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise OutputPathError(
            f"{name}: cannot make the folder {path.parent} for {path}: {error.strerror or error}"
        ) from error
    writable = os.access(path, os.W_OK) if path.exists() else os.access(path.parent, os.W_OK)
    if not writable:
        raise OutputPathError(f"{name}: {path} is not writable (permission denied)")
    return path


def write_image(image: np.ndarray, path: str | Path) -> None:
    """Write an RGB ``uint8`` ``(H, W, 3)`` image, a grey ``uint8`` ``(H, W)`` one or a
    ``bool`` mask as PNG (or any format OpenCV writes, chosen by the extension); the folder is
    made if missing.

    Raises
    ------
    ArgumentTypeError
        ``image`` is not a ``uint8`` or ``bool`` array (floats: scale to 0..255 and cast).
    ArgumentValueError
        An empty image, a shape other than ``(H, W)`` / ``(H, W, 3)``, or an unknown extension.
    OutputPathError
        The file cannot be written (folder, permission, full device); the message names it.
    """
    if not isinstance(image, np.ndarray) or image.dtype not in (np.uint8, np.bool_):
        kind = image.dtype if isinstance(image, np.ndarray) else type(image).__name__
        raise ArgumentTypeError(f"image must be a uint8 or bool array, got {kind}")
    if image.ndim not in (2, 3) or (image.ndim == 3 and image.shape[2] != 3):
        raise ArgumentValueError(f"image must have shape (H, W) or (H, W, 3), got {image.shape}")
    if image.size == 0:
        raise ArgumentValueError(f"image is empty: shape {image.shape}")
    path = check_output_path(path, name="image file", image=True)
    if image.dtype == bool:
        image = image.astype(np.uint8) * 255
    if image.ndim == 3:
        image = cv2.cvtColor(image, cv2.COLOR_RGB2BGR)
    encoded, data = cv2.imencode(path.suffix, image)
    if not encoded:
        raise OutputPathError(f"could not encode an image for {path}")
    try:
        with open(path, "wb") as file:
            file.write(data.tobytes())
    except OSError as error:
        raise OutputPathError(f"cannot write {path}: {error.strerror or error}") from error
