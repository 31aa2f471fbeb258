"""Episode videos that play in browsers and notebooks: H.264 (yuv420p) MP4, written as frames come.

:class:`VideoWriter` streams RGB frames to ffmpeg (the binary shipped by ``imageio-ffmpeg``)
one at a time, so that a long episode never holds its frames in memory. :func:`side_by_side`
joins the robot view and the overhead perception view into one frame.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from robots.checks import ArgumentValueError, StateError

__all__ = ["VideoError", "VideoWriter", "side_by_side"]


class VideoError(RuntimeError):
    """No H.264 encoder is available (ffmpeg missing), or ffmpeg failed while writing."""


def _ffmpeg_frames(path: Path, size: tuple[int, int], fps: float):
    """A started ``imageio_ffmpeg.write_frames`` generator for an H.264 yuv420p MP4."""
    try:
        import imageio_ffmpeg

        imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError) as error:
        raise VideoError(
            "writing H.264 video needs ffmpeg: install the imageio-ffmpeg package (it ships an "
            f"ffmpeg binary) or point IMAGEIO_FFMPEG_EXE at one ({error})"
        ) from error
    frames = imageio_ffmpeg.write_frames(
        str(path), size, fps=fps, codec="libx264", pix_fmt_in="rgb24", pix_fmt_out="yuv420p",
        # browsers play yuv420p, which needs even sides; sizes are checked to be even, so
        # nothing is rescaled
        macro_block_size=2, quality=None,
        # ultrafast: the encoder shares the CPU with the simulation (20 ms a 1280 x 480 frame
        # against 37 ms with veryfast and 50 ms with the default, benchmarks/bench_video.py),
        # and rendered scenes still compress below OpenCV's mp4v
        output_params=["-preset", "ultrafast", "-crf", "23", "-movflags", "+faststart"],
        ffmpeg_log_level="error",
    )  # fmt: skip
    try:
        frames.send(None)
    except OSError as error:  # the binary named by IMAGEIO_FFMPEG_EXE is missing or broken
        raise VideoError(
            f"writing H.264 video needs ffmpeg, which did not start: {error}"
        ) from error
    return frames


class VideoWriter:
    """Write RGB frames to an H.264 MP4 file as they come (open, :meth:`append`, :meth:`close`).

    The file is opened at the first frame, whose size every later frame must have. Use it as a
    context manager, or call :meth:`close` (idempotent) to finish the file.

    Parameters
    ----------
    path : path
        Output file (``.mp4``); its folder is created.
    fps : float
        Frames per second (> 0).

    Attributes
    ----------
    frame_count : int
        Frames written so far.
    size : tuple of int or None
        (width, height) of the frames, pixels (None before the first).

    Raises
    ------
    VideoError
        At the first frame, when ffmpeg is not available.
    """

    def __init__(self, path: str | Path, *, fps: float = 10.0) -> None:
        if isinstance(fps, bool) or not isinstance(fps, int | float) or not fps > 0:
            raise ArgumentValueError(f"fps must be a positive number, got {fps!r}")
        self.path = Path(path)
        if self.path.suffix.lower() != ".mp4":
            raise ArgumentValueError(f"video path must end in .mp4, got {self.path}")
        self.fps = float(fps)
        self.frame_count = 0
        self.size: tuple[int, int] | None = None
        self._frames = None
        self._closed = False

    def append(self, frame: np.ndarray) -> None:
        """Encode one frame.

        Parameters
        ----------
        frame : np.ndarray, shape (H, W, 3), uint8
            RGB; H and W even (yuv420p), the same for every frame.
        """
        if self._closed:
            raise StateError(f"the video {self.path} is closed")
        frame = np.asarray(frame)
        if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
            raise ArgumentValueError(
                f"frames must be (H, W, 3) uint8 RGB, got {frame.dtype} {frame.shape}"
            )
        height, width = frame.shape[:2]
        if self.size is None:
            if width % 2 or height % 2:
                raise ArgumentValueError(
                    f"H.264 yuv420p frames need even sides, got {width}x{height}"
                )
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._frames = _ffmpeg_frames(self.path, (width, height), self.fps)
            self.size = (width, height)
        elif (width, height) != self.size:
            raise ArgumentValueError(
                f"frame {self.frame_count} is {width}x{height}, expected "
                f"{self.size[0]}x{self.size[1]}"
            )
        try:
            self._frames.send(np.ascontiguousarray(frame))
        except (OSError, RuntimeError) as error:
            raise VideoError(f"ffmpeg failed writing {self.path}: {error}") from error
        self.frame_count += 1

    def close(self) -> None:
        """Finish the file (nothing is written if no frame came)."""
        if self._frames is not None and not self._closed:
            self._frames.close()
        self._closed = True

    def __enter__(self) -> VideoWriter:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


def side_by_side(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """``right`` fitted into a box of ``left``'s size (aspect kept, black bars) and put beside it.

    Parameters
    ----------
    left, right : np.ndarray, shape (H, W, 3), uint8
        RGB images.

    Returns
    -------
    np.ndarray, shape (H_left, 2 W_left, 3), uint8
        The joined frame: its size depends on ``left`` only, so that frames of one video keep
        one size whatever ``right`` is.
    """
    for name, image in (("left", left), ("right", right)):
        if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
            raise ArgumentValueError(
                f"{name} must be (H, W, 3) uint8 RGB, got {image.dtype} {image.shape}"
            )
    height, width = left.shape[:2]
    scale = min(height / right.shape[0], width / right.shape[1])
    size = (max(int(round(right.shape[1] * scale)), 1), max(int(round(right.shape[0] * scale)), 1))
    box = np.zeros_like(left)
    top, start = (height - size[1]) // 2, (width - size[0]) // 2
    box[top : top + size[1], start : start + size[0]] = cv2.resize(
        right, size, interpolation=cv2.INTER_AREA
    )
    return np.concatenate([left, box], axis=1)
