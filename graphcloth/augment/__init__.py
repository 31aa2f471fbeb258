"""Graph augmentations for garment graphs, in PyTorch Geometric's transform style.

Structure augmentations replace a graph's edges (``PPRDiffusion``, ``HeatDiffusion``,
``LeafDiffusion``); feature augmentations move node positions (``PerturbNodes``,
``HorizontalFlip``, ``VerticalFlip``). Every transform copies its input, works on a ``Data`` or
on a ``Batch`` (graph by graph) and takes an explicit seed where it samples. The plain
functions work on numpy arrays and networkx graphs.
"""

from graphcloth.augment.compose import Compose, RandomChoice
from graphcloth.augment.diffusion import (
    adjacency_matrix,
    adjacency_of_graph,
    heat_matrix,
    ppr_matrix,
    sparse_edges,
    threshold_sparsify,
    top_k_edges,
    top_k_sparsify,
)
from graphcloth.augment.diffusion_transforms import HeatDiffusion, PPRDiffusion
from graphcloth.augment.flips import HorizontalFlip, VerticalFlip, flip_horizontal, flip_vertical
from graphcloth.augment.leaves import LeafDiffusion, add_leaf_edges, leaf_pairs
from graphcloth.augment.perturb import (
    PerturbNodes,
    bounded_offsets,
    leaf_parents,
    perturb_contour,
    perturb_leaves,
)

__all__ = [
    "Compose",
    "HeatDiffusion",
    "HorizontalFlip",
    "LeafDiffusion",
    "PPRDiffusion",
    "PerturbNodes",
    "RandomChoice",
    "VerticalFlip",
    "add_leaf_edges",
    "adjacency_matrix",
    "adjacency_of_graph",
    "bounded_offsets",
    "flip_horizontal",
    "flip_vertical",
    "heat_matrix",
    "leaf_pairs",
    "leaf_parents",
    "perturb_contour",
    "perturb_leaves",
    "ppr_matrix",
    "sparse_edges",
    "threshold_sparsify",
    "top_k_edges",
    "top_k_sparsify",
]
