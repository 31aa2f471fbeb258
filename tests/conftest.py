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
