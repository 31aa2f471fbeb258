"""Locate the Baxter description (URDF, SRDF, meshes) of the installed example-robot-data."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from importlib.metadata import PackageNotFoundError, distribution
from pathlib import Path

_DISTRIBUTION = "example-robot-data"
_SHARE = "cmeel.prefix/share"
_BAXTER = "example-robot-data/robots/baxter_description"
_PACKAGE_URI = "package://"


class AssetNotFoundError(RuntimeError):
    """The Baxter description files could not be found in the installed packages."""


@dataclass(frozen=True)
class BaxterAssets:
    """Paths of the Baxter description files.

    Attributes
    ----------
    urdf : Path
        ``baxter.urdf``.
    srdf : Path
        ``baxter_manipulation.srdf`` (disabled collision pairs).
    package_dir : Path
        Folder that ``package://`` mesh URIs of the URDF are relative to.
    """

    urdf: Path
    srdf: Path
    package_dir: Path

    def resolve_mesh(self, uri: str) -> Path:
        """Return the file a URDF mesh URI (``package://...`` or a plain path) points to."""
        if uri.startswith(_PACKAGE_URI):
            path = self.package_dir / uri[len(_PACKAGE_URI) :]
        else:
            path = Path(uri)
            if not path.is_absolute():
                path = self.urdf.parent / path
        if not path.is_file():
            raise AssetNotFoundError(f"mesh {uri!r} not found (looked at {path})")
        return path


@lru_cache(maxsize=1)
def baxter_assets() -> BaxterAssets:
    """Find the Baxter URDF, SRDF and mesh folder through the installed ``example-robot-data``.

    Returns
    -------
    BaxterAssets
        Paths of the description files.

    Raises
    ------
    AssetNotFoundError
        If the package is not installed or lacks the Baxter files.
    """
    try:
        dist = distribution(_DISTRIBUTION)
    except PackageNotFoundError as exc:
        raise AssetNotFoundError(
            f"the {_DISTRIBUTION!r} package is not installed; install it with pip"
        ) from exc
    share = Path(str(dist.locate_file(_SHARE)))
    root = share / _BAXTER
    assets = BaxterAssets(
        urdf=root / "urdf" / "baxter.urdf",
        srdf=root / "srdf" / "baxter_manipulation.srdf",
        package_dir=share,
    )
    for path in (assets.urdf, assets.srdf):
        if not path.is_file():
            raise AssetNotFoundError(f"{path} is missing from the {_DISTRIBUTION!r} package")
    return assets
