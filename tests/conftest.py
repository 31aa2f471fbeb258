"""Shared test set-up: one mesh cache, one Baxter model and one torch thread per run."""

import pytest


@pytest.fixture(scope="session")
def cache(tmp_path_factory):
    """One MuJoCo mesh cache for the whole run: Baxter's meshes are converted once."""
    return tmp_path_factory.mktemp("mesh_cache")


@pytest.fixture(scope="session")
def full():
    """The whole Baxter model (both arms), loaded once."""
    from robots.baxter import load_baxter

    return load_baxter()


@pytest.fixture
def one_thread():
    """Small batches run fastest on one thread on the shared CI machine; restored afterwards."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@pytest.fixture(scope="session")
def local_ray():
    """One local Ray with two workers for every test that runs trials on Ray (Ray refuses a
    second ``ray.init`` in one process); shut down at the end of the run."""
    ray = pytest.importorskip(
        "ray", reason="Ray is the optional [ray] extra (make test installs it)"
    )
    from graphcloth.trials import init_local_ray

    init_local_ray(workers=2)
    yield ray
    ray.shutdown()


@pytest.fixture
def ellipse_silhouettes():
    """Make a :class:`~graphcloth.sorting.experiment.SilhouetteSet` of jittered ellipses, 4
    views per item: ``make(rng, shapes={category: (a, b)}, items=, size=, jitter=, zoom=None)``
    (semi-axes a, b in pixels before the zoom; with a zoom the views carry pixel sizes of
    4 mm / zoom)."""
    import numpy as np

    from graphcloth.sorting.experiment import SilhouetteSet

    def make(rng, *, shapes, items, size, jitter, zoom=None):
        r, c = np.mgrid[:size, :size]
        masks, categories, names = [], [], []
        for category, axes in shapes.items():
            for k in range(items):
                for _ in range(4):
                    a, b = ((zoom or 1.0) * (v + rng.uniform(-jitter, jitter)) for v in axes)
                    masks.append(((r - size / 2) / a) ** 2 + ((c - size / 2) / b) ** 2 <= 1.0)
                    categories.append(category)
                    names.append(f"{category}/{k}")
        masks = np.stack(masks)
        return SilhouetteSet(
            masks=masks,
            greys=masks.astype(np.uint8) * 200,
            categories=np.array(categories),
            items=np.array(names),
            seconds_per_item=0.0,
            pixel_sizes=None if zoom is None else np.full(len(masks), 0.004 / zoom),
        )

    return make


@pytest.fixture
def middle_pick():
    """Aim a pick at a bin scene's single garment, at its middle pixel, as the episode aims:
    ``aim(scene, frame_z) -> (tip, approach, run, close, release)``, with ``frame_z(tip)`` the
    grasp frame's world height for the pinch descent's fingertip height ``tip`` (m); the
    approach is the planned pick motion up to its close, and ``run(trajectory)``, ``close()``
    (the items held) and ``release()`` act on the scene."""
    import numpy as np

    from graphcloth.pipeline.bin_chain import pinch_descent
    from graphcloth.pipeline.bin_motion import plan_pick_motion
    from graphcloth.pipeline.bin_scene import ARM
    from planners.motion import execute_trajectory
    from robots.pile_grasp import close_gripper, open_gripper

    def aim(scene, frame_z):
        view = scene.view()
        own = view.labels > 0
        rows, cols = np.nonzero(own)
        xy = np.array([[np.median(cols), np.median(rows)]])
        tip = float(pinch_descent(scene, view).tips(xy, own)[0])
        surface = view.camera.pixel_to_world(
            xy[0, 0], xy[0, 1], view.depth[int(xy[0, 1]), int(xy[0, 0])]
        )
        grasp = np.array([surface[0], surface[1], frame_z(tip)])
        release = np.array([*scene.drop_off.center_xy, scene.workcell.table.top_z + 0.2])
        motion = plan_pick_motion(
            scene.planner, grasp, release, start=scene.arm_q(), home=scene.home,
            mode="planner", rng=1,
        )  # fmt: skip
        approach, _ = motion.split_at_close()

        def run(trajectory):
            execute_trajectory(trajectory, scene.simulation)

        def close():
            return close_gripper(scene.pile, ARM, scene.grasp_site(), depth=None).items

        return tip, approach, run, close, lambda: open_gripper(scene.pile, ARM)

    return aim
