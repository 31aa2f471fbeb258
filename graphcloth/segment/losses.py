"""The ``M_W``-weighted cross-entropy that trains the decoder on pseudo-labels."""

from __future__ import annotations

import torch

from robots.checks import ArgumentValueError


def weighted_cross_entropy(
    logits: torch.Tensor, target: torch.Tensor, weight: torch.Tensor
) -> torch.Tensor:
    """Mean over pixels of ``M_W * CE(logits, target)``.

    With ``weight`` all ones this is the plain cross-entropy; a pixel of weight 0 (a patch far
    from its cluster centre) adds nothing, so the decoder is free to be unsure there. The mean
    is over all pixels, not over the weights, so down-weighted pixels are not made up for.

    Parameters
    ----------
    logits : (B, C, H, W) float
    target : (B, H, W) int64 classes in 0..C-1
    weight : (B, H, W) float, ``M_W`` in [0, 1]

    Returns
    -------
    scalar tensor
    """
    if logits.ndim != 4 or target.shape != (logits.shape[0], *logits.shape[2:]):
        raise ArgumentValueError(
            f"logits (B, C, H, W) {tuple(logits.shape)} and target (B, H, W) "
            f"{tuple(target.shape)} do not match"
        )
    if weight.shape != target.shape:
        raise ArgumentValueError(
            f"weight {tuple(weight.shape)} must match target {tuple(target.shape)}"
        )
    if torch.any(weight < 0):
        raise ArgumentValueError("weight must be non-negative")
    ce = torch.nn.functional.cross_entropy(logits, target, reduction="none")
    return (weight * ce).mean()
