"""Streaming H.264 episode videos: what is written decodes, frame for frame, as H.264."""

import numpy as np
import pytest

from graphcloth.pipeline.video import VideoWriter, side_by_side
from robots.checks import StateError


def _frames(n, width=64, height=48):
    rng = np.random.default_rng(0)
    base = rng.integers(0, 256, size=(height, width, 3), dtype=np.uint8)
    return [np.roll(base, 4 * k, axis=1) for k in range(n)]


def test_written_video_decodes_as_h264_with_every_frame(tmp_path):
    import imageio_ffmpeg

    path = tmp_path / "clip.mp4"
    frames = _frames(7)
    with VideoWriter(path, fps=5) as video:
        for frame in frames:
            video.append(frame)
    assert video.frame_count == 7
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = reader.__next__()
    decoded = [np.frombuffer(f, np.uint8).reshape(48, 64, 3) for f in reader]
    assert meta["codec"].startswith("h264")
    assert meta["size"] == (64, 48)
    assert meta["fps"] == pytest.approx(5)
    assert len(decoded) == 7
    # lossy, but the content is the frames': each decoded frame is nearest its own source
    for k, image in enumerate(decoded):
        errors = [np.abs(image.astype(int) - f.astype(int)).mean() for f in frames]
        assert int(np.argmin(errors)) == k


def test_frames_are_encoded_as_they_come(tmp_path):
    path = tmp_path / "clip.mp4"
    video = VideoWriter(path)
    for frame in _frames(80):
        video.append(frame)
    # ffmpeg has the file open and is encoding while frames come; closing finishes it
    import time

    for _ in range(50):
        if path.exists():
            break
        time.sleep(0.1)
    open_size = path.stat().st_size
    video.close()
    assert path.stat().st_size > open_size
    video.close()
    with pytest.raises(StateError, match="closed"):
        video.append(_frames(1)[0])


def test_bad_frames_are_refused(tmp_path):
    video = VideoWriter(tmp_path / "clip.mp4")
    with pytest.raises(ValueError, match="even sides"):
        video.append(np.zeros((5, 8, 3), np.uint8))
    with pytest.raises(ValueError, match="uint8 RGB"):
        video.append(np.zeros((4, 8), np.uint8))
    video.append(np.zeros((4, 8, 3), np.uint8))
    with pytest.raises(ValueError, match="expected 8x4"):
        video.append(np.zeros((6, 8, 3), np.uint8))
    video.close()
    with pytest.raises(ValueError, match="fps"):
        VideoWriter(tmp_path / "clip.mp4", fps=0)
    with pytest.raises(ValueError, match=".mp4"):
        VideoWriter(tmp_path / "clip.avi")


def test_missing_ffmpeg_is_a_clear_error(tmp_path, monkeypatch):
    from graphcloth.pipeline.video import VideoError

    monkeypatch.setenv("IMAGEIO_FFMPEG_EXE", str(tmp_path / "no-ffmpeg"))
    with pytest.raises(VideoError, match="needs ffmpeg"):
        VideoWriter(tmp_path / "clip.mp4").append(np.zeros((4, 8, 3), np.uint8))


def test_side_by_side_fits_the_panel_into_the_left_frame():
    left = np.full((48, 64, 3), 10, np.uint8)
    right = np.full((20, 20, 3), 200, np.uint8)
    joined = side_by_side(left, right)
    assert joined.shape == (48, 128, 3)
    assert (joined[:, :64] == 10).all()
    # a square panel in a 64x48 box: 48x48 in the middle, black bars either side
    assert (joined[:, 64 + 8 : 64 + 56] == 200).all()
    assert (joined[:, 64:72] == 0).all() and (joined[:, 120:] == 0).all()


def test_episode_recorder_streams_the_robot_and_perception_views(tmp_path):
    import imageio_ffmpeg

    from graphcloth.pipeline.artifacts import EpisodeRecorder
    from graphcloth.pipeline.results import EpisodeResult
    from graphcloth.pipeline.runner import PerceptionRecord
    from graphcloth.pipeline.scene import make_scene
    from graphcloth.planning import fold_skeleton
    from planners.task import fold_plan

    recorder = EpisodeRecorder(tmp_path / "episode")
    with make_scene(
        "trousers", seed=1, edge_length=0.05, self_collision=False, settle_s=0.2,
        image_size=(160, 120), cache=str(tmp_path / "cache"),
    ) as scene:  # fmt: skip
        recorder.watch(scene)
        recorder.frame()  # before any perception: a black panel
        observation = scene.observe()
        skeleton = fold_skeleton(observation.mask, category="trousers")
        plan = fold_plan(skeleton, category="trousers")
        recorder.perceived(PerceptionRecord(0, observation, skeleton, plan))
        for _ in range(3):
            scene.settle(0.05)
            recorder.frame()
        result = EpisodeResult("fold", "trousers", plan=plan)
        written = recorder.finish(result)
    assert set(written) == {"result", "plan", "video"}
    reader = imageio_ffmpeg.read_frames(str(written["video"]))
    meta = reader.__next__()
    frames = [np.frombuffer(f, np.uint8).reshape(480, 1280, 3) for f in reader]
    assert meta["codec"].startswith("h264") and meta["size"] == (1280, 480)
    assert len(frames) == 4
    # the robot view at 640 x 480 on the left; the panel is black until the first perception,
    # then shows the overhead view (the table's colour fills most of it)
    assert frames[0][:, :640].mean() > 50
    assert frames[0][:, 640:].max() < 20
    assert frames[-1][:, 640:].mean() > 50
    assert (tmp_path / "episode" / "perception_0_plan.png").exists()
