"""Geometry shared by the planners in a garment's frame: the frame's rotation, a mask's
boundary pixels, and a leaf added to a skeleton graph where a plan must pick."""

from __future__ import annotations

import cv2
import networkx as nx
import numpy as np

from robots.checks import ArgumentValueError

__all__ = ["add_leaf", "boundary_points", "frame_rotation", "outer_contours", "pixel_moments"]


def frame_rotation(up: tuple[float, float]) -> np.ndarray:
    """Rotation taking ``up`` (image coordinates) to (0, -1): the garment's frame."""
    ux, uy = np.asarray(up, np.float64) / np.hypot(*up)
    return np.array([[-uy, ux], [-ux, -uy]])


def boundary_points(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """The mask's boundary pixels (K, 2) (x, y) float64 (every contour, holes' too: the
    garment pixels nearest anything off the garment), its centroid (2,) and the square root
    of its area (pixels). Far fewer points than the mask's pixels, for nearest-pixel and
    extreme-pixel searches."""
    # Every boundary pixel lies in the garment's bounding box: trace only that (OpenCV
    # traces an image as if framed by zeros, so the contours, their order and, shifted back
    # by the box's corner, their points are the whole image's), and take the box's moments,
    # shifted: the same integer sums, without the empty rest of the image.
    mask = np.asarray(mask, bool)  # no copy for a bool mask; a 0/255 one counts as 0/1
    x0, y0, box_w, box_h = cv2.boundingRect(mask.view(np.uint8))
    box = np.ascontiguousarray(mask[y0 : y0 + box_h, x0 : x0 + box_w]).view(np.uint8)
    contours, _ = cv2.findContours(
        box, cv2.RETR_LIST, cv2.CHAIN_APPROX_NONE, offset=(int(x0), int(y0))
    )
    points = np.concatenate([c[:, 0] for c in contours])
    area, m10, m01 = pixel_moments(box.view(bool))
    centre = np.array([m10 + x0 * area, m01 + y0 * area]) / area
    return points.astype(np.float64), centre, float(np.sqrt(area))


def pixel_moments(mask: np.ndarray) -> tuple[float, float, float]:
    """``cv2.moments(mask, binaryImage=True)``'s ``m00``, ``m10`` and ``m01`` of a ``bool``
    mask (H, W): its pixel count and the sums of their x and of their y. They are integers,
    summed exactly here from OpenCV's row and column counts (about a seventh of
    ``cv2.moments``' time, which computes every moment to the third order).

    Raises
    ------
    robots.checks.ArgumentValueError
        Not a 2-D ``bool`` array.
    """
    if not isinstance(mask, np.ndarray) or mask.ndim != 2 or mask.dtype != np.bool_:
        shape = getattr(mask, "shape", None)
        raise ArgumentValueError(
            f"pixel_moments takes a 2-D bool mask, got {type(mask).__name__}"
            f" {getattr(mask, 'dtype', '')}{shape}"
        )
    pixels = mask.view(np.uint8)
    columns = cv2.reduce(pixels, 0, cv2.REDUCE_SUM, dtype=cv2.CV_32S).ravel().astype(np.int64)
    rows = cv2.reduce(pixels, 1, cv2.REDUCE_SUM, dtype=cv2.CV_32S).ravel().astype(np.int64)
    area = int(columns.sum())
    x_sum = int(columns @ np.arange(len(columns), dtype=np.int64))
    y_sum = int(rows @ np.arange(len(rows), dtype=np.int64))
    return float(area), float(x_sum), float(y_sum)


def outer_contours(mask: np.ndarray) -> tuple[np.ndarray, ...]:
    """``cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)``'s contours of a
    ``bool`` mask, traced on its bounding box only (the same contours, in the same order, with
    the same points: see :func:`boundary_points`)."""
    x0, y0, box_w, box_h = cv2.boundingRect(mask.view(np.uint8))
    box = np.ascontiguousarray(mask[y0 : y0 + box_h, x0 : x0 + box_w]).view(np.uint8)
    contours, _ = cv2.findContours(
        box, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE, offset=(int(x0), int(y0))
    )
    return contours


def add_leaf(graph: nx.Graph, xy: np.ndarray, mask: np.ndarray) -> int:
    """Join a new leaf at ``xy`` (pixels) by a straight edge to the nearest node it can reach
    across the garment (``mask``): the nearest node outright can lie across a gap (a sleeve's
    end beside the hem corner folded under), and joining the leaf there would make that
    sleeve's end an inner node. Where no node can (a mask too thin for a straight line), the
    nearest one."""
    nodes = list(graph.nodes)
    positions = np.array([graph.nodes[n]["pos"] for n in nodes], np.float64)
    order = np.argsort(np.linalg.norm(positions - xy, axis=1), kind="stable")
    nearest = nodes[int(order[0])]
    height, width = mask.shape
    for index in order:
        start = positions[index]
        steps = max(int(np.ceil(np.abs(xy - start).max())), 1)
        line = np.rint(start + np.linspace(0.0, 1.0, steps + 1)[:, None] * (xy - start)).astype(int)
        x = np.clip(line[:, 0], 0, width - 1)
        y = np.clip(line[:, 1], 0, height - 1)
        if mask[y, x].all():
            nearest = nodes[int(index)]
            break
    start = np.asarray(graph.nodes[nearest]["pos"], np.float64)
    steps = max(int(np.ceil(np.abs(xy - start).max())), 1)
    path = np.rint(start + np.linspace(0.0, 1.0, steps + 1)[:, None] * (xy - start))
    new = graph.number_of_nodes()
    graph.add_node(new, pos=(float(xy[0]), float(xy[1])), kind="leaf")
    graph.add_edge(
        nearest, new, path=path.astype(int).tolist(), length=float(np.linalg.norm(xy - start))
    )
    if graph.nodes[nearest]["kind"] == "leaf":
        graph.nodes[nearest]["kind"] = "inner"
    return new
