"""Training checkpoints (resume) and final weights (safetensors)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import torch
from safetensors.torch import load_file, save_file
from torch import nn

from robots.checks import ArgumentValueError


@dataclass(frozen=True)
class ResumedTraining:
    """Where a restored checkpoint left training.

    Attributes
    ----------
    epoch
        Epochs done.
    losses
        Mean training loss of each epoch done.
    """

    epoch: int
    losses: list[float]


def save_checkpoint(
    path: str | Path,
    *,
    model: nn.Module,
    optimizer: torch.optim.Optimizer,
    epoch: int,
    losses: list[float],
    config: dict[str, Any],
) -> None:
    """Write model and optimiser state after ``epoch`` epochs (atomic replace)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_suffix(path.suffix + ".partial")
    torch.save(
        {
            "model": model.state_dict(),
            "optimizer": optimizer.state_dict(),
            "epoch": epoch,
            "losses": list(losses),
            "config": json.dumps(config, sort_keys=True),
        },
        partial,
    )
    partial.replace(path)


def load_checkpoint(
    path: str | Path,
    *,
    model: nn.Module,
    optimizer: torch.optim.Optimizer,
    config: dict[str, Any],
) -> ResumedTraining:
    """Restore a checkpoint written with the same config into ``model`` and ``optimizer``.

    Raises
    ------
    ArgumentValueError
        If the checkpoint was written with a different training config.
    """
    state = torch.load(Path(path), weights_only=True, map_location="cpu")
    if state["config"] != json.dumps(config, sort_keys=True):
        raise ArgumentValueError(
            f"checkpoint {path} was written with a different config: {state['config']}"
        )
    model.load_state_dict(state["model"])
    optimizer.load_state_dict(state["optimizer"])
    return ResumedTraining(int(state["epoch"]), [float(v) for v in state["losses"]])


def save_weights(path: str | Path, model: nn.Module, *, config: dict[str, Any]) -> None:
    """Model weights as safetensors, with the config in the file's metadata."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tensors = {name: t.detach().contiguous() for name, t in model.state_dict().items()}
    save_file(tensors, str(path), metadata={"config": json.dumps(config, sort_keys=True)})


def load_weights(path: str | Path, model: nn.Module) -> None:
    """Load safetensors weights into ``model`` (strict: every tensor must match)."""
    model.load_state_dict(load_file(str(path)))
