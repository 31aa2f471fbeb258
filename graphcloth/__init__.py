"""graphcloth: graph-based task and motion planning on garments."""

from graphcloth._version import __version__

__all__ = ["__version__"]
