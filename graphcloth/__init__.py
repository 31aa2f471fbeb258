"""graphcloth: graph-based task and motion planning on garments."""

__version__ = "0.1.0"
