import numpy as np
import pytest

from graphcloth.sorting.stereo import block_matching_disparity, depth_from_disparity, top_item

BACK, FRONT = 8, 24  # disparities of the background plane and of a raised square, pixels


def _pair(rng: np.random.Generator):
    """A rectified pair of random-dot planes: a raised square in front of a background."""
    h, w = 120, 200
    back = rng.integers(0, 256, size=(h, w + 64)).astype(np.uint8)
    front = rng.integers(0, 256, size=(h, w + 64)).astype(np.uint8)
    left = back[:, :w].copy()  # left(x) = right(x - d)
    right = back[:, BACK : BACK + w].copy()
    rows, cols = slice(40, 80), slice(100, 150)
    left[rows, cols] = front[rows, cols]
    shifted = slice(cols.start - FRONT, cols.stop - FRONT)
    right[rows, shifted] = front[rows, cols]
    square = np.zeros((h, w), bool)
    square[rows, cols] = True
    # Background pixels just left of the square in the left image are hidden in the right one.
    occluded = np.zeros((h, w), bool)
    occluded[rows, cols.start - (FRONT - BACK) : cols.start] = True
    return left, right, square, occluded


def test_block_matching_recovers_known_disparity_and_drops_occlusions():
    left, right, square, occluded = _pair(np.random.default_rng(0))
    result = block_matching_disparity(left, right, max_disparity=32, block=11)
    core = np.zeros_like(square)
    core[46:74, 106:144] = True
    assert result.valid[core].mean() > 0.95
    np.testing.assert_allclose(result.disparity[core & result.valid], FRONT, atol=1.0)
    background = np.zeros_like(square)
    background[5:30, 60:190] = True
    np.testing.assert_allclose(result.disparity[background & result.valid], BACK, atol=1.0)
    # The left-right check removes most of the occluded strip (block edges keep a few).
    inner_occluded = np.zeros_like(occluded)
    inner_occluded[46:74] = occluded[46:74]
    assert result.valid[inner_occluded].mean() < 0.3
    without_check = block_matching_disparity(left, right, max_disparity=32, lr_tolerance=1e6)
    assert without_check.valid[inner_occluded].mean() > result.valid[inner_occluded].mean()


def test_top_item_is_the_raised_square():
    left, right, square, _ = _pair(np.random.default_rng(1))
    result = block_matching_disparity(left, right, max_disparity=32)
    depth = depth_from_disparity(result.disparity, focal_px=400.0, baseline_m=0.1)
    labels = np.ones(square.shape, np.int32)
    labels[square] = 2
    top = top_item(labels, depth)
    assert top.area == 2
    assert top.mean_depth == pytest.approx(400.0 * 0.1 / FRONT, rel=0.05)


def test_bad_inputs_raise():
    with pytest.raises(ValueError, match="multiple of 16"):
        block_matching_disparity(
            np.zeros((20, 20), np.uint8), np.zeros((20, 20), np.uint8), max_disparity=10
        )
    with pytest.raises(ValueError, match="one shape"):
        block_matching_disparity(np.zeros((20, 20), np.uint8), np.zeros((20, 21), np.uint8))
    with pytest.raises(ValueError, match="valid depth"):
        top_item(np.ones((4, 4), int), np.full((4, 4), np.nan))


def _noise_material(spec, name: str, rng: np.random.Generator) -> str:
    import mujoco

    texture = spec.add_texture()
    texture.name = f"{name}_texture"
    texture.type = mujoco.mjtTexture.mjTEXTURE_2D
    texture.width = texture.height = 256
    texture.nchannel = 3
    noise = rng.integers(0, 256, size=(64, 64), dtype=np.uint8)
    texture.data = np.repeat(np.kron(noise, np.ones((4, 4), np.uint8))[..., None], 3, 2).tobytes()
    material = spec.add_material()
    material.name = f"{name}_material"
    material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = texture.name
    return material.name


def test_rendered_pair_gives_the_plane_depth_and_the_lr_check_drops_occlusions():
    """MuJoCo renders a random-textured floor 1 m below a downward camera and a raised block;
    the camera moved by the baseline along its image x is the right image (a rectified pair,
    :func:`graphcloth.sorting.episode_scene.moved_camera`)."""
    import mujoco

    from graphcloth.sorting.episode_scene import moved_camera
    from robots.rendering import CameraRenderer, camera_from_mujoco

    rng = np.random.default_rng(3)
    spec = mujoco.MjSpec()
    spec.visual.global_.offwidth, spec.visual.global_.offheight = 320, 240
    floor = _noise_material(spec, "floor", rng)
    block = _noise_material(spec, "block", rng)
    world = spec.worldbody
    plane = world.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[2, 2, 0.1], pos=[0, 0, 0])
    plane.material = floor
    box = world.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.08, 0.08, 0.25], pos=[0, 0, 0.25])
    box.material = block
    world.add_light(pos=[0, 0, 3], dir=[0, 0, -1], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)
    world.add_camera(name="top", pos=[0, 0, 1.0], quat=[1, 0, 0, 0], fovy=60)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    baseline = 0.08
    with CameraRenderer(model, 240, 320) as renderer:
        left = renderer.rgb(data, "top")
        camera = camera_from_mujoco(model, data, "top", height=240, width=320)
        pose = camera.pose.copy()
        pose[:3, 3] += baseline * pose[:3, 0]
        with moved_camera(model, data, "top", pose):
            right = renderer.rgb(data, "top")
        # the camera is back where it was
        np.testing.assert_array_equal(renderer.rgb(data, "top"), left)
    result = block_matching_disparity(left, right, max_disparity=48, block=11)
    depth = depth_from_disparity(result.disparity, focal_px=camera.focal, baseline_m=baseline)
    rows, cols = np.mgrid[:240, :320]
    # f = 208 px: the floor 1 m away at d = 16.6 px, the block's top 0.5 m away at 33.3 px,
    # seen over columns 127..193 (no side wall shows from straight above)
    floor_pixels = (np.abs(cols - 160) > 50) & (cols > 60) & result.valid
    assert floor_pixels.sum() > 5000
    np.testing.assert_allclose(np.median(depth[floor_pixels]), 1.0, rtol=0.02)
    top = (np.abs(cols - 160) < 25) & (np.abs(rows - 120) < 25) & result.valid
    assert top.sum() > 500
    np.testing.assert_allclose(np.median(depth[top]), 0.5, rtol=0.03)
    # the floor just left of the block (columns 111..126) is hidden from the right camera
    # behind the block: the left-right check drops most of it
    hidden = (cols >= 113) & (cols <= 125) & (np.abs(rows - 120) < 25)
    assert result.valid[hidden].mean() < 0.5
