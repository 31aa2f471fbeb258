"""The storage table's trained segmentation rows: network segmenters trained on piles of the
storage workcell itself, with :mod:`graphcloth.segment`'s public API.

The piles are the storage scenes' own (:class:`~graphcloth.pipeline.store_scene.StoreScene`:
same items, mesh, camera and images), drawn from pile seeds :data:`TRAIN_SEED` and up, apart
from every trial's seed, and seen once before any grasp. The models are trained by
:func:`graphcloth.segment.experiment.train_methods` (the encoder pretrained on these images,
then the ``M_W``-weighted, the unweighted and the supervised decoder) and written as
``<row>.safetensors`` (``ours``, ``unweighted``, ``supervised``), the files
``graphcloth experiment storage --models`` reads.
"""

from __future__ import annotations

from pathlib import Path

from robots.checks import check_integer

__all__ = ["TRAIN_SEED", "storage_training_scenes", "train_storage_segmenters"]

#: First pile seed of the training scenes (the trials' pile seeds are the experiment's seed and
#: up: keep them below this).
TRAIN_SEED = 1_000_000


def storage_training_scenes(
    scenes: int,
    *,
    items: int,
    edge_length: float,
    image_size: tuple[int, int],
) -> list:
    """``scenes`` settled storage piles seen from the overhead camera, as segmentation data.

    Returns
    -------
    list of graphcloth.segment.data.PileScene
        Pile seeds ``TRAIN_SEED``, ``TRAIN_SEED + 1``, ...; ``instances`` are the renderer's
        labels (item on top per pixel).
    """
    from graphcloth.datasets.piles import REFERENCE_ITEMS
    from graphcloth.pipeline.store_config import StoreConfig
    from graphcloth.pipeline.store_scene import StoreScene
    from graphcloth.segment.data import PileScene

    check_integer(scenes, "scenes", minimum=1)
    found = []
    for index in range(scenes):
        seed = TRAIN_SEED + index
        config = StoreConfig(items=items, edge_length=edge_length, image_size=image_size, seed=seed)
        with StoreScene(config) as scene:
            view = scene.view()
        found.append(
            PileScene(
                rgb=view.rgb,
                depth=view.depth,
                instances=view.labels.astype("int32"),
                categories=tuple(REFERENCE_ITEMS[:items]),
                name=f"storage-s{seed}",
            )
        )
    return found


def train_storage_segmenters(
    out: str | Path,
    *,
    scenes: int,
    items: int,
    edge_length: float,
    image_size: tuple[int, int],
    quick: bool = True,
    rng: int = 0,
) -> dict[str, Path]:
    """Train the network rows on :func:`storage_training_scenes` and write them under ``out``.

    Parameters
    ----------
    out : path
        Folder of ``ours.safetensors``, ``unweighted.safetensors``, ``supervised.safetensors``
        (and ``encoder.safetensors``); files already there are used as they are.
    scenes, items, edge_length, image_size
        The training piles (as :func:`storage_training_scenes`).
    quick : bool
        :data:`graphcloth.segment.experiment.QUICK` training lengths (frozen encoder, minutes
        on 2 CPU cores), else :data:`~graphcloth.segment.experiment.FULL`.
    rng : int
        Seeds the training.

    Returns
    -------
    dict of str -> Path
        The model file per row name.
    """
    import torch

    from graphcloth.segment.experiment import FULL, QUICK, train_methods

    out = Path(out)
    names = ("ours", "unweighted", "supervised")
    paths = {name: out / f"{name}.safetensors" for name in names}
    if all(path.is_file() for path in paths.values()):
        return paths
    torch.set_num_threads(1)
    train = storage_training_scenes(
        scenes, items=items, edge_length=edge_length, image_size=image_size
    )
    train_methods(train, size=QUICK if quick else FULL, rng=rng, out=out)
    return paths
