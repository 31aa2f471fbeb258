"""Reading and writing images at the edge of the library (OpenCV's BGR stays inside here)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
from PIL import Image, UnidentifiedImageError

__all__ = ["ImageReadError", "read_image", "read_pixels", "write_image"]


class ImageReadError(ValueError):
    """An image file is missing, empty, truncated or corrupt (the message names it)."""


def _decode(path: str | Path, mode: str | None) -> np.ndarray:
    """Decode an image file with Pillow, converted to ``mode`` if given.

    Pillow reports a truncated file, where OpenCV returns a half-grey image; every failure
    (missing, empty, truncated, corrupt) becomes an :class:`ImageReadError` naming the file.
    """
    try:
        with Image.open(path) as image:
            image.load()
            return np.asarray(image if mode is None else image.convert(mode))
    except (OSError, UnidentifiedImageError, SyntaxError) as error:
        raise ImageReadError(f"cannot read an image from {path}: {error}") from error


def read_pixels(path: str | Path) -> np.ndarray:
    """Read an image file as stored: ``(H, W)`` grey or ``(H, W, C)``, ``uint8`` or wider."""
    return _decode(path, None)


def read_image(path: str | Path) -> np.ndarray:
    """Read an image file as RGB ``uint8`` ``(H, W, 3)``.

    Raises :class:`ImageReadError` if it is unreadable.
    """
    return _decode(path, "RGB")


def write_image(image: np.ndarray, path: str | Path) -> None:
    """Write an RGB ``uint8`` image or a ``bool`` mask as PNG (or any format cv2 knows)."""
    if image.dtype == bool:
        image = image.astype(np.uint8) * 255
    if image.ndim == 3:
        image = cv2.cvtColor(image, cv2.COLOR_RGB2BGR)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(path), image):
        raise OSError(f"could not write {path}")
