"""Graph augmentations for garment graphs, in PyTorch Geometric's transform style.

Structure augmentations replace a graph's edges (``PPRDiffusion``, ``HeatDiffusion``,
``LeafDiffusion``); feature augmentations move node positions (``PerturbNodes``,
``HorizontalFlip``, ``VerticalFlip``). Every transform copies its input and works on a ``Data``
or on a whole ``Batch`` at once (per-graph image sizes and draws through ``batch`` / ``ptr``,
no loop over graphs), on the input's device; feature augmentations of CPU tensors run fused
numba kernels (:mod:`graphcloth.augment.fused`), tested equal to the torch path other devices
take. Random transforms take ``rng`` (an int seed, a
numpy or a torch Generator); a graph draws the same alone or in any batch (the rule is in
:mod:`graphcloth.augment.random`). Whatever each graph draws, every graph of an output has the
same attributes, so that every composition collates. Edge lengths (pixels) live in
``edge_attr`` (E, 1); ``edge_weight`` is a propagation weight (diffusion coefficients). A
perturbed edge's path is stored by its ends (:mod:`graphcloth.augment.edges`): read paths'
pixels through :func:`draw_paths`. The plain functions work on numpy arrays and networkx
graphs.
"""

from graphcloth.augment.compose import Compose, RandomChoice
from graphcloth.augment.diffusion import (
    adjacency_matrix,
    adjacency_of_graph,
    heat_dense,
    heat_matrix,
    ppr_dense,
    ppr_matrix,
    sparse_edges,
    threshold_sparsify,
    top_k_edges,
    top_k_sparsify,
)
from graphcloth.augment.diffusion_transforms import HeatDiffusion, PPRDiffusion
from graphcloth.augment.edges import draw_paths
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
    "draw_paths",
    "flip_horizontal",
    "flip_vertical",
    "heat_dense",
    "heat_matrix",
    "leaf_pairs",
    "leaf_parents",
    "perturb_contour",
    "perturb_leaves",
    "ppr_dense",
    "ppr_matrix",
    "sparse_edges",
    "threshold_sparsify",
    "top_k_edges",
    "top_k_sparsify",
]
