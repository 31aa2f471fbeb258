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
    "MVGRL": "mvgrl",
    "MVGRLConfig": "train_mvgrl",
    "embed_graphs": "train_mvgrl",
    "graph_views": "train_mvgrl",
    "mvgrl_model": "train_mvgrl",
    "train_mvgrl": "train_mvgrl",
    "SimCLRConfig": "train_simclr",
    "embed_images": "train_simclr",
    "image_inputs": "train_simclr",
    "simclr_model": "train_simclr",
    "train_simclr": "train_simclr",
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
