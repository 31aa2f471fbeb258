"""Convert the URDF's COLLADA (.DAE) meshes to STL once, into a cache folder MuJoCo can read."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import platformdirs

from robots.checks import ArgumentValueError

#: Environment variable that overrides the cache folder.
CACHE_ENV = "GRAPHCLOTH_CACHE_DIR"


def cache_dir(override: str | os.PathLike | None = None) -> Path:
    """Folder for converted meshes.

    Parameters
    ----------
    override : path, optional
        Used as is when given; else ``$GRAPHCLOTH_CACHE_DIR``; else the user cache folder
        (``platformdirs.user_cache_dir("graphcloth")``). A ``meshes`` sub-folder is used.

    Returns
    -------
    Path
        The folder (created if missing).
    """
    if override is not None:
        root = Path(override)
    elif os.environ.get(CACHE_ENV):
        root = Path(os.environ[CACHE_ENV])
    else:
        root = Path(platformdirs.user_cache_dir("graphcloth"))
    folder = root / "meshes"
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def converted_mesh(source: Path, folder: Path) -> Path:
    """STL copy of a mesh file, converted on first use.

    The cached name carries a hash of the source's path, size and modification time, so a
    changed source is converted again and never served stale.

    Parameters
    ----------
    source : Path
        A mesh file trimesh can read (.DAE through pycollada, .STL, .OBJ ...); units kept.
    folder : Path
        Cache folder, from :func:`cache_dir`.

    Returns
    -------
    Path
        The binary STL file.
    """
    status = source.stat()
    key = f"{source.resolve()}|{status.st_size}|{status.st_mtime_ns}"
    digest = hashlib.sha256(key.encode()).hexdigest()[:16]
    target = folder / f"{source.stem}-{digest}.stl"
    if target.is_file():
        return target
    # trimesh takes most of a second to import: only pay for it when converting
    import trimesh

    mesh = trimesh.load(str(source), force="mesh")
    if len(mesh.faces) == 0:
        raise ArgumentValueError(f"mesh {source} has no triangles")
    # write then rename, so that concurrent processes never read a half-written file
    partial = folder / f".{target.name}.{os.getpid()}.part"
    mesh.export(str(partial), file_type="stl")
    os.replace(partial, target)
    return target
