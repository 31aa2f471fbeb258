"""Reading and writing images at the edge of the library (OpenCV's BGR stays inside here)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

__all__ = ["read_image", "write_image"]


def read_image(path: str | Path) -> np.ndarray:
    """Read an image file as RGB ``uint8`` ``(H, W, 3)``; raises ``ValueError`` if unreadable."""
    raw = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if raw is None:
        raise ValueError(f"cannot read an image from {path} (missing, empty or corrupt)")
    return cv2.cvtColor(raw, cv2.COLOR_BGR2RGB)


def write_image(image: np.ndarray, path: str | Path) -> None:
    """Write an RGB ``uint8`` image or a ``bool`` mask as PNG (or any format cv2 knows)."""
    if image.dtype == bool:
        image = image.astype(np.uint8) * 255
    if image.ndim == 3:
        image = cv2.cvtColor(image, cv2.COLOR_RGB2BGR)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(path), image):
        raise OSError(f"could not write {path}")
