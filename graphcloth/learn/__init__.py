"""Graph and image representation learning on garments.

MVGRL (two GCN views, local-global Jensen-Shannon loss) on skeleton and contour graphs,
SimCLR baselines (small ResNet, NT-Xent) on RGB, masked RGB and binary images, seeded training
loops with checkpoints, and the linear-evaluation / k-NN protocol.
"""

from graphcloth.learn.evaluation import (
    EvaluationResult,
    knn_evaluation,
    linear_evaluation,
    split_validation,
    top_k_accuracy,
)
from graphcloth.learn.mvgrl import MVGRL
from graphcloth.learn.train_mvgrl import (
    MVGRLConfig,
    embed_graphs,
    graph_views,
    mvgrl_model,
    train_mvgrl,
)
from graphcloth.learn.train_simclr import (
    SimCLRConfig,
    embed_images,
    image_inputs,
    simclr_model,
    train_simclr,
)
from graphcloth.learn.views import PairBatch, TwoViewGraphs, ViewSpec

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
