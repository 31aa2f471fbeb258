"""The installed version of graphcloth, read from its metadata (pyproject.toml is the source)."""

from importlib import metadata

try:
    __version__ = metadata.version("graphcloth")
except metadata.PackageNotFoundError:  # a source tree that was never installed
    __version__ = "0+unknown"
