"""Graph and image representation learning on garments.

MVGRL (two GCN views, local-global Jensen-Shannon loss) on skeleton and contour graphs,
SimCLR baselines (small ResNet, NT-Xent) on RGB, masked RGB and binary images, seeded training
loops with checkpoints, and the linear-evaluation / k-NN protocol.
"""

import importlib

# Names load their module (and torch) on first use, so that light modules of this package,
# such as reports, can be imported without torch.
_EXPORTS = {
    "EvaluationResult": "evaluation",
    "knn_evaluation": "evaluation",
    "linear_evaluation": "evaluation",
    "split_validation": "evaluation",
    "top_k_accuracy": "evaluation",
    "ValidationSplit": "evaluation",
    "MVGRL": "mvgrl",
    "MVGRLConfig": "mvgrl_training",
    "embed_graphs": "mvgrl_training",
    "graph_views": "mvgrl_training",
    "mvgrl_model": "mvgrl_training",
    "train_mvgrl": "mvgrl_training",
    "SimCLRConfig": "simclr_training",
    "embed_images": "simclr_training",
    "image_inputs": "simclr_training",
    "simclr_model": "simclr_training",
    "train_simclr": "simclr_training",
    "PairBatch": "views",
    "TwoViewGraphs": "views",
    "ViewSpec": "views",
}

__all__ = [
    "MVGRL",
    "EvaluationResult",
    "MVGRLConfig",
    "PairBatch",
    "SimCLRConfig",
    "TwoViewGraphs",
    "ValidationSplit",
    "ViewSpec",
    "embed_graphs",
    "embed_images",
    "graph_views",
    "image_inputs",
    "knn_evaluation",
    "linear_evaluation",
    "mvgrl_model",
    "simclr_model",
    "split_validation",
    "top_k_accuracy",
    "train_mvgrl",
    "train_simclr",
]


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(f"{__name__}.{_EXPORTS[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
