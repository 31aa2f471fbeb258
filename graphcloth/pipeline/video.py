"""Writing rendered frames as an MP4 video (OpenCV's ``mp4v`` codec)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

__all__ = ["write_video"]


def write_video(frames: list[np.ndarray], path: str | Path, *, fps: float = 10.0) -> Path:
    """Write RGB frames to an MP4 file.

    Parameters
    ----------
    frames : list of np.ndarray, shape (H, W, 3), uint8
        RGB frames, all the same size.
    path : path
        Output file; the suffix should be ``.mp4``.
    fps : float
        Frames per second (> 0).

    Returns
    -------
    Path
        The written file.
    """
    if not frames:
        raise ValueError("no frames to write")
    if not fps > 0:
        raise ValueError(f"fps must be positive, got {fps}")
    shape = frames[0].shape
    if len(shape) != 3 or shape[2] != 3 or frames[0].dtype != np.uint8:
        raise ValueError(f"frames must be (H, W, 3) uint8 RGB, got {frames[0].dtype} {shape}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    writer = cv2.VideoWriter(
        str(path), cv2.VideoWriter_fourcc(*"mp4v"), float(fps), (shape[1], shape[0])
    )
    if not writer.isOpened():
        raise OSError(f"OpenCV cannot open a video writer for {path}")
    try:
        for index, frame in enumerate(frames):
            if frame.shape != shape:
                raise ValueError(f"frame {index} has shape {frame.shape}, expected {shape}")
            writer.write(cv2.cvtColor(frame, cv2.COLOR_RGB2BGR))
    finally:
        writer.release()
    return path
