"""Benchmark of the episode video writers: streaming H.264 against the buffered ``mp4v`` peer.

The frames are an episode's: the robot view (640 x 480) beside the overhead perception view,
1280 x 480 RGB, made here from one real render of a scene with the camera moving a little per
frame (so that the encoder has motion to code). Per writer: encoding time per frame (ms),
peak memory the Python process holds for the video (MiB, ``tracemalloc``), and the file size.
The peer is what ``write_video`` did before: every frame kept in a list, then written with
OpenCV's ``mp4v`` codec (which browsers do not play).

Run: ``python benchmarks/bench_video.py [--quick]``.
"""

import argparse
import tempfile
import time
import tracemalloc
from pathlib import Path

import cv2
import numpy as np

from graphcloth.pipeline.artifacts import RobotView
from graphcloth.pipeline.scene import make_scene
from graphcloth.pipeline.video import VideoWriter, side_by_side


def _base_frame() -> np.ndarray:
    with make_scene("short-sleeve-top", seed=0, edge_length=0.05, self_collision=False) as scene:
        view = RobotView(scene)
        frame = side_by_side(view(), scene.observe().rgb)
        view.close()
    return frame


def _frames(base: np.ndarray, n: int):
    """``n`` new frames, one at a time, as an episode renders them."""
    for k in range(n):
        yield np.roll(base, 2 * k, axis=1)  # a pan: every frame differs from the last


def _streaming(frames, path: Path) -> None:
    with VideoWriter(path, fps=10) as video:
        for frame in frames:
            video.append(frame)


def _buffered_mp4v(frames, path: Path) -> None:
    kept = list(frames)
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), 10.0, (1280, 480))
    for frame in kept:
        writer.write(cv2.cvtColor(frame, cv2.COLOR_RGB2BGR))
    writer.release()


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="60 frames instead of 300")
    args = parser.parse_args(argv)
    n = 60 if args.quick else 300
    base = _base_frame()
    print(f"{n} frames of {base.shape[1]}x{base.shape[0]} RGB")
    results = {}
    with tempfile.TemporaryDirectory() as folder:
        for name, write in (
            ("streaming H.264", _streaming),
            ("buffered mp4v (peer)", _buffered_mp4v),
        ):
            path = Path(folder) / f"{name.split()[0]}.mp4"
            tracemalloc.start()
            start = time.perf_counter()
            write(_frames(base, n), path)
            seconds = time.perf_counter() - start
            peak = tracemalloc.get_traced_memory()[1] / 2**20
            tracemalloc.stop()
            results[name] = (1e3 * seconds / n, peak, path.stat().st_size / 2**20)
            print(f"{name:22s} {results[name][0]:6.1f} ms/frame  peak {peak:7.1f} MiB  "
                  f"file {results[name][2]:5.2f} MiB")  # fmt: skip
    ours, peer = results["streaming H.264"], results["buffered mp4v (peer)"]
    print(
        f"ratio (streaming / peer): time {ours[0] / peer[0]:.2f}x, memory {ours[1] / peer[1]:.3f}x"
    )


if __name__ == "__main__":
    main()
