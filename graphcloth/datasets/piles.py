"""Rendered piles of cloth: RGB-D images with per-item ground truth, written to and read from disk.

A scene is the reference set of items (a towel, three tops and three shorts by default) drawn
from the garment generator at ``scale`` of their sampled size (so that they fit Baxter's reach
and the basket), each in its own fabric look, dropped onto the workcell's table
(:mod:`robots.pile`) with the basket beside the pile and Baxter's arms parked, and seen by the
overhead camera. Scene ``i`` of a dataset with seed ``s`` is drawn from
``numpy.random.default_rng([s, i])``: the same scene comes out alone or in a batch.

Files (:data:`FORMAT` describes them, and is written as ``DIR/FORMAT.md``;
:func:`read_pile_scene` reads a scene back)::

    DIR/manifest.json                 configuration, split, scene list
    DIR/scenes/000000/rgb.png         H x W RGB, 8 bit
    DIR/scenes/000000/depth.npy       H x W float32, metres along the optical axis
    DIR/scenes/000000/labels.png      H x W uint8: 0 = no cloth, k = item k on top (1-based)
    DIR/scenes/000000/scene.json      camera intrinsics / extrinsics, items (category, fabric)
    DIR/scenes/000000/vertices.npz    item_k: (V, 3) world vertices (m), triangles_k: (T, 3)

Each scene folder is written under a temporary name and renamed when complete, so that an
interrupted run leaves no partial scene; each scene is a trial of :mod:`graphcloth.trials`
(``DIR/trials/scene-NNNNNN.json``), so a rerun makes only the missing ones, in this process,
in several, or on Ray.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from graphcloth.datasets.pile_scenes import (
    REFERENCE_ITEMS,
    TOWEL,
    PileConfig,
    PileScene,
    generate_pile_scene,
    sample_pile_items,
    towel_outline,
)
from graphcloth.datasets.pile_world import PileWorld, build_pile_world, settle_pile_world
from graphcloth.trials import TRIALS_FOLDER, Trial, TrialRunner
from robots.checks import ArgumentValueError

__all__ = [
    "DATASET_SIZES",
    "FORMAT_VERSION",
    "REFERENCE_ITEMS",
    "TOWEL",
    "PileConfig",
    "PileDatasetError",
    "PileScene",
    "PileSceneRecord",
    "PileWorld",
    "build_pile_world",
    "generate_pile_scene",
    "pile_scene_trial",
    "pile_split",
    "read_pile_manifest",
    "read_pile_scene",
    "sample_pile_items",
    "settle_pile_world",
    "towel_outline",
    "write_pile_dataset",
    "write_pile_scene",
]

#: Written into every manifest; bumped when the files change meaning.
FORMAT_VERSION = 1
#: What the files of a pile dataset hold (written as ``DIR/FORMAT.md``).
FORMAT = """\
# Pile dataset format

version: {version}

(`version` is `FORMAT-DATA`: FORMAT counts changes of the files' meaning; DATA is a digest of
the manifest's seed, scene count and config, so that it changes whenever the data do.)

Rendered cloth piles (graphcloth `dataset piles`, module `graphcloth.datasets.piles`): each
scene is a pile of cloth items dropped onto the workcell table in MuJoCo, seen from the
overhead camera, with ground truth from MuJoCo's segmentation render.

## Files

- `manifest.json`: `format_version`, `seed`, `scenes` (count), `config` (every generation
  option: items, image_size [W, H], scale, mesh edge_length, pile centre, camera ...),
  `split` ({{"train": n, "val": m}}: the first n scenes are train, the rest val), `complete`
  (false while generating), `entries`: [{{"index", "split", "path"}}] of the scenes written.
- `scenes/NNNNNN/` (6-digit scene index; a folder appears only when complete):
  - `rgb.png`: H x W x 3, 8-bit RGB.
  - `depth.npy`: H x W float32, **metres** along the optical axis (z-depth, not ray length),
    from MuJoCo's depth buffer; no invalid pixels (the floor is always seen).
  - `labels.png`: H x W uint8 instance image: 0 = no cloth (table, basket, robot, floor),
    k = item k (1-based) is the item seen on top at that pixel. The visible mask of item k is
    `labels == k`: masks are disjoint and their union is every cloth pixel.
  - `scene.json`:
    - `index`, `seed` (dataset seed; the scene is drawn from numpy
      `default_rng([seed, index])`), `split` ("train" | "val"), `image_size` [W, H];
    - `camera`: `intrinsics` K (3x3, pixels; u = column right, v = row down, centre of the
      top-left pixel at (0, 0)), `camera_to_world` (4x4), `world_to_camera` (4x4), `near`,
      `far` (m). Camera frame as in MuJoCo / OpenGL: x right, y up, looking along **-z**, so a
      pixel (u, v) with depth d is the camera point
      ((u - cx) d / fx, -(v - cy) d / fy, -d). World frame = Baxter's base, metres, z up;
    - `table_z`: height of the table top (m, world);
    - `items`: one per item, in label order: `label` (1..K), `category` ("towel" or a
      garment category), `look` {{`rgb` [0..1]^3, `pattern` plain|stripes|checks|melange,
      `pattern_rgb`, `period` (m), `angle` (rad)}}, `fabric` {{`mass_per_area` (kg/m^2),
      `friction`, `edge_length` (m)}}, `visible_pixels`, `vertex_count`;
    - `simulated_s`, `final_speed`, `wall_s`, `cpu_s`: settling time simulated (s; the
      config's `settle_s` if the pile had not come to rest), the fastest vertex when rendered
      (m/s; < 0.05 at rest), and the wall and CPU time of making the scene (s).
  - `vertices.npz`: `item_{{k}}` (V, 3) float32 settled world vertices (m) and
    `triangles_{{k}}` (T, 3) int32 of item k (0-based k: label k + 1).
- `trials/scene-NNNNNN.json`: the record of making scene NNNNNN (`graphcloth.trials`: its
  config, seed, wall time, host, and `failure`, the reason, if it failed); a rerun makes the
  scenes with no record or a failed one.

Read a scene with `graphcloth.datasets.piles.read_pile_scene(folder)` (rgb, depth, labels,
description, masks (K, H, W)) and the manifest with `read_pile_manifest(root)`.
"""
#: (train, validation) scene counts: the reference split and the quick one (CI, ``--quick``).
DATASET_SIZES: dict[str, tuple[int, int]] = {"reference": (640, 440), "quick": (14, 10)}
_SCENES = "scenes"


def pile_split(scenes: int) -> tuple[int, int]:
    """(train, validation) counts of a dataset of ``scenes``, in the reference proportion."""
    if scenes < 1:
        raise ArgumentValueError(f"a dataset needs at least one scene, got {scenes}")
    train, val = DATASET_SIZES["reference"]
    n_val = int(round(scenes * val / (train + val)))
    n_val = min(max(n_val, 1 if scenes > 1 else 0), scenes - 1 if scenes > 1 else 0)
    return scenes - n_val, n_val


def _scene_name(index: int) -> str:
    return f"{index:06d}"


def write_pile_scene(scene: PileScene, folder: str | os.PathLike, *, split: str) -> Path:
    """Write a scene's files into ``folder`` (created, or replaced if it exists), atomically.

    Returns
    -------
    pathlib.Path
        The folder.
    """
    from graphcloth.io import write_image

    folder = Path(folder)
    temporary = folder.with_name(f".partial-{folder.name}")
    if temporary.exists():
        shutil.rmtree(temporary)
    temporary.mkdir(parents=True)
    write_image(scene.rgb, temporary / "rgb.png")
    np.save(temporary / "depth.npy", scene.depth.astype(np.float32))
    import cv2

    if not cv2.imwrite(str(temporary / "labels.png"), scene.labels):
        raise OSError(f"could not write {temporary / 'labels.png'}")
    arrays = {f"item_{k}": v.astype(np.float32) for k, v in enumerate(scene.vertices)}
    arrays.update({f"triangles_{k}": t.astype(np.int32) for k, t in enumerate(scene.triangles)})
    np.savez_compressed(temporary / "vertices.npz", **arrays)
    height, width = scene.labels.shape
    description = {
        "index": scene.index,
        "seed": scene.seed,
        "split": split,
        "image_size": [width, height],
        "camera": {
            "intrinsics": scene.intrinsics.tolist(),
            "camera_to_world": scene.camera_to_world.tolist(),
            "world_to_camera": np.linalg.inv(scene.camera_to_world).tolist(),
            "near": scene.near,
            "far": scene.far,
        },
        "table_z": scene.table_z,
        "items": scene.items,
        "simulated_s": scene.simulated_s,
        "final_speed": scene.final_speed,
        "wall_s": scene.wall_s,
        "cpu_s": scene.cpu_s,
    }
    (temporary / "scene.json").write_text(json.dumps(description, indent=1))
    if folder.exists():
        shutil.rmtree(folder)
    temporary.rename(folder)
    return folder


class PileDatasetError(RuntimeError):
    """Scenes of a pile dataset failed; the others are written (rerun to retry the failed)."""


def write_pile_dataset(
    out: str | os.PathLike,
    *,
    scenes: int,
    seed: int = 0,
    config: PileConfig | None = None,
    workers: int = 1,
    runner: TrialRunner | None = None,
    fresh: bool = False,
    progress: bool = True,
) -> dict:
    """Generate (or finish) a pile dataset in ``out``: scenes already there are kept.

    Each scene is one trial of :mod:`graphcloth.trials` (record ``out/trials/scene-NNNNNN.json``:
    its config, seed, timings or why it failed), run in this process, in ``workers`` processes
    or on Ray (``runner``). A scene depends only on (config, seed, index), so the files are the
    same whichever runs it. On a Ray cluster the workers write the scene folders: ``out`` must
    be on a file system they all see.

    Parameters
    ----------
    out : path
        Dataset folder (created).
    scenes : int
        Number of scenes (>= 1); split into train and validation by :func:`pile_split`
        (the first ones train).
    seed : int
        Dataset seed (>= 0).
    config : PileConfig, optional
    workers : int
        Processes generating scenes at once on this machine (>= 1), without ``runner``.
    runner : TrialRunner, optional
        How the scenes run (``TrialRunner(ray="local")``, ``TrialRunner(ray="auto")`` ...);
        default ``TrialRunner(processes=workers, progress=progress)``.
    fresh : bool
        Remove the dataset's scenes, records and manifest first and start over.
    progress : bool
        Show a progress bar (without ``runner``; a runner has its own setting).

    Returns
    -------
    dict
        The manifest (also written to ``out/manifest.json``).

    Raises
    ------
    ArgumentValueError
        If ``out`` holds a dataset of another configuration, seed or size, or ``workers`` is
        given with a ``runner``.
    PileDatasetError
        If scenes failed (recorded with their reason; the manifest is left incomplete).
    """
    config = PileConfig() if config is None else config
    if seed < 0:
        raise ArgumentValueError(f"seed must be >= 0, got {seed}")
    if workers < 1:
        raise ArgumentValueError(f"workers must be >= 1, got {workers}")
    if runner is not None and workers != 1:
        raise ArgumentValueError("give workers or a runner, not both")
    n_train, n_val = pile_split(scenes)
    root = Path(out)
    manifest_path = root / "manifest.json"
    if fresh:
        for folder in (root / _SCENES, root / TRIALS_FOLDER):
            if folder.is_dir():
                shutil.rmtree(folder)
        manifest_path.unlink(missing_ok=True)
    (root / _SCENES).mkdir(parents=True, exist_ok=True)
    manifest = {
        "format_version": FORMAT_VERSION,
        "seed": seed,
        "scenes": scenes,
        "config": config.to_json(),
        "split": {"train": n_train, "val": n_val},
    }
    if manifest_path.exists():
        old = json.loads(manifest_path.read_text())
        mismatch = [k for k in manifest if old.get(k) != manifest[k]]
        if mismatch:
            raise ArgumentValueError(
                f"{root} holds a pile dataset with other {', '.join(mismatch)}; "
                "use another folder or the same options to resume"
            )
    digest = hashlib.sha1(json.dumps(manifest, sort_keys=True).encode()).hexdigest()[:8]
    (root / "FORMAT.md").write_text(FORMAT.format(version=f"{FORMAT_VERSION}-{digest}"))
    if not manifest_path.exists():  # claim the folder before the first scene lands in it
        _write_manifest(manifest_path, {**manifest, "complete": False, "entries": []})
    trials = [
        Trial(_scene_key(i), seed, {"pile": manifest["config"], "index": i, "split": split})
        for i in range(scenes)
        for split in [_split(i, n_train)]
    ]
    _forget_missing_scenes(root, trials)
    runner = runner or TrialRunner(processes=workers, progress=progress)
    run = runner.run(functools.partial(pile_scene_trial, root=str(root)), trials, root)
    written = [i for i in range(scenes) if (_scene_folder(root, i) / "scene.json").exists()]
    manifest = {
        **manifest,
        "complete": not run.failed,
        "entries": _entries(written, n_train),
    }
    _write_manifest(manifest_path, manifest)
    if run.failed:
        first = run.failed[0]
        raise PileDatasetError(
            f"{len(run.failed)} of {scenes} scenes failed (recorded in {root / TRIALS_FOLDER}; "
            f"rerun to retry them), e.g. {first.key}: {first.failure}"
        )
    return manifest


def pile_scene_trial(config: dict, seed: int, *, root: str) -> dict:
    """Trial function of one scene: generate it and write its folder under ``root``.

    ``config`` holds the dataset's ``pile`` config (JSON), the scene's ``index`` and ``split``.
    Returns the scene's folder (relative to ``root``) and timings.
    """
    pile = _pile_config(config["pile"])
    index = int(config["index"])
    scene = generate_pile_scene(pile, seed, index)
    folder = write_pile_scene(scene, _scene_folder(Path(root), index), split=config["split"])
    return {
        "index": index,
        "path": folder.relative_to(root).as_posix(),
        "wall_s": scene.wall_s,
        "cpu_s": scene.cpu_s,
        "simulated_s": scene.simulated_s,
        "final_speed": scene.final_speed,
    }


def _pile_config(document: dict) -> PileConfig:
    """The PileConfig of :meth:`PileConfig.to_json` (lists back to tuples)."""
    return PileConfig(**{k: tuple(v) if isinstance(v, list) else v for k, v in document.items()})


def _scene_key(index: int) -> str:
    return f"scene-{_scene_name(index)}"


def _forget_missing_scenes(root: Path, trials: list[Trial]) -> None:
    """Drop the records of scenes whose folder is gone, so that they are made again."""
    for trial in trials:
        record = root / TRIALS_FOLDER / f"{trial.key}.json"
        if (
            record.exists()
            and not (_scene_folder(root, trial.config["index"]) / "scene.json").exists()
        ):
            record.unlink()


def _scene_folder(root: Path, index: int) -> Path:
    return root / _SCENES / _scene_name(index)


def _split(index: int, n_train: int) -> str:
    return "train" if index < n_train else "val"


def _entries(indices, n_train: int) -> list[dict]:
    return [
        {"index": i, "split": _split(i, n_train), "path": f"{_SCENES}/{_scene_name(i)}"}
        for i in indices
    ]


def _write_manifest(path: Path, manifest: dict) -> None:
    temporary = path.with_name(f".{path.name}.partial")
    temporary.write_text(json.dumps(manifest, indent=1))
    temporary.replace(path)


def read_pile_manifest(root: str | os.PathLike) -> dict:
    """The manifest of a pile dataset (see :func:`write_pile_dataset`)."""
    path = Path(root) / "manifest.json"
    if not path.exists():
        raise FileNotFoundError(f"{root} has no manifest.json: not a pile dataset")
    return json.loads(path.read_text())


@dataclass(frozen=True, eq=False)
class PileSceneRecord:
    """A scene read back from disk (see the module docstring for the files).

    Attributes
    ----------
    rgb : np.ndarray, (H, W, 3) uint8
    depth : np.ndarray, (H, W) float32, metres
    labels : np.ndarray, (H, W) uint8
    description : dict
        ``scene.json``: camera, items, split, seed.
    """

    rgb: np.ndarray
    depth: np.ndarray
    labels: np.ndarray
    description: dict = field(default_factory=dict)

    @property
    def masks(self) -> np.ndarray:
        """Visible mask of each item, (K, H, W) bool (item k at position k - 1)."""
        count = len(self.description["items"])
        return self.labels[None] == np.arange(1, count + 1)[:, None, None]

    @property
    def intrinsics(self) -> np.ndarray:
        """K, (3, 3), pixels."""
        return np.asarray(self.description["camera"]["intrinsics"])


def read_pile_scene(folder: str | os.PathLike) -> PileSceneRecord:
    """Read one scene folder written by :func:`write_pile_scene`."""
    import cv2

    from graphcloth.io import read_image

    folder = Path(folder)
    if not (folder / "scene.json").exists():
        raise FileNotFoundError(f"{folder} is not a complete pile scene (no scene.json)")
    labels = cv2.imread(str(folder / "labels.png"), cv2.IMREAD_UNCHANGED)
    if labels is None:
        raise OSError(f"could not read {folder / 'labels.png'}")
    return PileSceneRecord(
        rgb=read_image(folder / "rgb.png"),
        depth=np.load(folder / "depth.npy"),
        labels=labels,
        description=json.loads((folder / "scene.json").read_text()),
    )
