"""Data-parallel training over processes with ``torch.distributed``.

Every process holds the whole model and computes its share of each global batch (a contiguous
shard of the batch's sample indices). The contrastive losses compare every sample with every
other sample of the batch, so the representations of all shards are gathered (with gradients)
and every process computes the loss of the whole global batch. The gradient of a process's
parameters is then the world size times its shard's share of the global gradient, and
DistributedDataParallel's averaging over processes gives the single-process gradient: at the
same global batch size and seed, N processes train the same model as one, up to float
summation order. Batch norm layers share their batch statistics over processes for the same
reason (:class:`SharedBatchNorm`; torch's ``SyncBatchNorm`` runs on GPUs only).

Processes are started by ``torchrun`` (``RANK``, ``WORLD_SIZE``, ``LOCAL_RANK``,
``MASTER_ADDR`` and ``MASTER_PORT`` in the environment) or by :func:`launch` itself. The
backend is NCCL where CUDA is available (one GPU per process, ``cuda:LOCAL_RANK``), else gloo
on the CPU.
"""

from __future__ import annotations

import os
import socket
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

import numpy as np
import torch
import torch.distributed as dist
from torch import nn

from robots.checks import ArgumentValueError, check_integer

__all__ = [
    "SharedBatchNorm",
    "check_batches",
    "data_parallel",
    "gather_rows",
    "is_main_process",
    "launch",
    "launched_by_torchrun",
    "main_process_first",
    "mean_over_processes",
    "shard",
    "share_batch_norm",
    "training_device",
    "world",
]

TORCHRUN_VARIABLES = ("RANK", "WORLD_SIZE", "LOCAL_RANK")
#: Most processes :func:`launch` starts on one machine (one per core or GPU is the useful range).
MAX_PROCESSES = 1024


def world() -> tuple[int, int]:
    """(rank, world size) of this process; (0, 1) outside a process group."""
    if dist.is_available() and dist.is_initialized():
        return dist.get_rank(), dist.get_world_size()
    return 0, 1


def is_main_process() -> bool:
    """True on rank 0 (and outside a process group): the process that writes files."""
    return world()[0] == 0


def training_device() -> torch.device:
    """The device this process trains on: its GPU under NCCL, else the CPU."""
    if dist.is_available() and dist.is_initialized() and dist.get_backend() == "nccl":
        return torch.device("cuda", torch.cuda.current_device())
    return torch.device("cpu")


def shard(indices: Sequence[int]) -> list[int]:
    """This process's contiguous share of a global batch (sizes differ by at most one).

    Shards are in rank order, so gathering them in rank order gives the global batch's order.
    """
    rank, size = world()
    return [int(i) for i in np.array_split(np.asarray(indices, dtype=np.int64), size)[rank]]


def check_batches(num_samples: int, batch_size: int) -> None:
    """Every batch trained on must give each process at least one sample.

    Batches of one sample are skipped (no negatives), so the short last batch is trained on
    when it has at least 2 samples; it then needs one per process too.

    Raises
    ------
    ArgumentValueError
        If ``batch_size`` or the last batch is smaller than the world size.
    """
    size = world()[1]
    if size == 1:
        return
    last = num_samples % batch_size
    if batch_size < size or 2 <= last < size:
        raise ArgumentValueError(
            f"with {size} processes every batch needs at least {size} samples: {num_samples} "
            f"samples in batches of {batch_size} leave a batch of "
            f"{min(batch_size, last if last else batch_size)}; choose another batch size"
        )


class _GatherRows(torch.autograd.Function):
    """All processes' row blocks (padded to one size for the collective), with gradients.

    Every process computes the same loss from the gathered rows, so the gradient of a
    process's own rows is the sum over processes of their gradient for those rows.
    """

    @staticmethod
    def forward(ctx, tensor: torch.Tensor) -> torch.Tensor:
        size = dist.get_world_size()
        counts = torch.tensor([tensor.shape[0]], device=tensor.device)
        all_counts = [torch.zeros_like(counts) for _ in range(size)]
        dist.all_gather(all_counts, counts)
        rows = [int(c) for c in all_counts]
        padded = tensor.new_zeros((max(rows), *tensor.shape[1:]))
        padded[: tensor.shape[0]] = tensor
        blocks = [torch.empty_like(padded) for _ in range(size)]
        dist.all_gather(blocks, padded.contiguous())
        ctx.rows = rows
        ctx.rank = dist.get_rank()
        return torch.cat([block[:count] for block, count in zip(blocks, rows, strict=True)])

    @staticmethod
    def backward(ctx, grad: torch.Tensor) -> torch.Tensor:
        grad = grad.contiguous()
        dist.all_reduce(grad)
        start = sum(ctx.rows[: ctx.rank])
        return grad[start : start + ctx.rows[ctx.rank]]


def gather_rows(tensor: torch.Tensor) -> torch.Tensor:
    """Rows of ``tensor`` (n_r, ...) of every process, in rank order (sum n_r, ...).

    Differentiable; the identity outside a process group. Every process must call it, in the
    same order, and use the result in the same loss.
    """
    if world()[1] == 1:
        return tensor
    return _GatherRows.apply(tensor)


def mean_over_processes(total: torch.Tensor, count: torch.Tensor) -> torch.Tensor:
    """The mean ``sum_r total_r / sum_r count_r`` of per-process sums (scalars), for a loss
    that is a mean over the samples of a global batch whose shards the processes hold.

    Its value is the global mean on every process. Its gradient is this process's share,
    ``world size * d total_r / sum_r count_r``, so that DistributedDataParallel's average of
    the processes' gradients is the gradient of the global mean (what one process holding
    the whole batch would compute). Outside a process group it is ``total / count``. Every
    process must call it, in the same order.
    """
    size = world()[1]
    if size == 1:
        return total / count.clamp(min=1)
    sums = torch.stack([total.detach(), count.detach()]).double()
    dist.all_reduce(sums)
    global_count = sums[1].clamp(min=1)
    share = total * (size / global_count).to(total.dtype)
    # share - share.detach() is exactly 0: the value is the global mean, the gradient share's.
    return share - share.detach() + (sums[0] / global_count).to(total.dtype)


class _SumOverProcesses(torch.autograd.Function):
    @staticmethod
    def forward(ctx, tensor: torch.Tensor) -> torch.Tensor:
        total = tensor.clone()
        dist.all_reduce(total)
        return total

    @staticmethod
    def backward(ctx, grad: torch.Tensor) -> torch.Tensor:
        grad = grad.clone()
        dist.all_reduce(grad)
        return grad


class SharedBatchNorm(nn.modules.batchnorm._BatchNorm):
    """Batch norm whose training statistics are those of the global batch over processes.

    The state (weight, bias, running mean and variance) is a ``BatchNorm1d/2d/3d``'s, so
    checkpoints and weights load into the plain model. Outside training or outside a process
    group it is the plain batch norm.
    """

    def _check_input_dim(self, input: torch.Tensor) -> None:
        if input.dim() < 2:
            raise ArgumentValueError(f"expected at least 2D input, got {input.dim()}D")

    def forward(self, input: torch.Tensor) -> torch.Tensor:
        if not self.training or world()[1] == 1:
            return super().forward(input)
        self._check_input_dim(input)
        channels = input.shape[1]
        dims = [0, *range(2, input.dim())]
        wide = input.double()
        count = wide.new_tensor([input.numel() / channels])
        stats = _SumOverProcesses.apply(torch.cat([wide.sum(dims), (wide * wide).sum(dims), count]))
        total = stats[-1]
        mean = stats[:channels] / total
        variance = stats[channels : 2 * channels] / total - mean * mean
        if self.track_running_stats:
            with torch.no_grad():
                self.num_batches_tracked.add_(1)
                factor = (
                    1.0 / float(self.num_batches_tracked)
                    if self.momentum is None
                    else self.momentum
                )
                unbiased = variance * total / (total - 1)
                self.running_mean.mul_(1 - factor).add_(factor * mean.to(input.dtype))
                self.running_var.mul_(1 - factor).add_(factor * unbiased.to(input.dtype))
        shape = [1, channels] + [1] * (input.dim() - 2)
        scale = torch.rsqrt(variance + self.eps).to(input.dtype)
        out = (input - mean.to(input.dtype).view(shape)) * scale.view(shape)
        if self.affine:
            out = out * self.weight.view(shape) + self.bias.view(shape)
        return out


def share_batch_norm(module: nn.Module) -> nn.Module:
    """Replace every batch norm layer of ``module`` by a :class:`SharedBatchNorm` (in place).

    Each replacement keeps the layer's parameters and buffers (the same tensors).
    """
    for name, child in module.named_children():
        if isinstance(child, nn.modules.batchnorm._BatchNorm) and not isinstance(
            child, SharedBatchNorm
        ):
            shared = SharedBatchNorm(
                child.num_features,
                eps=child.eps,
                momentum=child.momentum,
                affine=child.affine,
                track_running_stats=child.track_running_stats,
            )
            shared.load_state_dict(child.state_dict())
            if child.affine:
                shared.weight, shared.bias = child.weight, child.bias
            shared.train(child.training)
            setattr(module, name, shared)
        else:
            share_batch_norm(child)
    return module


def data_parallel(module: nn.Module) -> nn.Module:
    """``module`` wrapped in DistributedDataParallel in a process group, else as it is."""
    if world()[1] == 1:
        return module
    from torch.nn.parallel import DistributedDataParallel

    device = training_device()
    device_ids = [device.index] if device.type == "cuda" else None
    return DistributedDataParallel(module, device_ids=device_ids)


@contextmanager
def main_process_first() -> Iterator[None]:
    """Rank 0 runs the block first (e.g. fills a dataset cache), then the others."""
    rank, size = world()
    if size > 1 and rank != 0:
        dist.barrier()
    yield
    if size > 1 and rank == 0:
        dist.barrier()


def launched_by_torchrun() -> bool:
    """True when ``torchrun`` (or another launcher of its conventions) started this process."""
    return all(name in os.environ for name in TORCHRUN_VARIABLES)


def _backend() -> str:
    return "nccl" if torch.cuda.is_available() else "gloo"


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def _run_in_group(
    rank: int, world_size: int, init_method: str, main: Callable[..., Any], args: tuple
) -> Any:
    backend = _backend()
    if backend == "nccl":
        torch.cuda.set_device(int(os.environ.get("LOCAL_RANK", rank)))
    dist.init_process_group(backend, init_method=init_method, rank=rank, world_size=world_size)
    try:
        return main(*args)
    finally:
        dist.destroy_process_group()


def _spawned(
    rank: int, world_size: int, init_method: str, main: Callable, args: tuple, errors
) -> None:
    try:
        _run_in_group(rank, world_size, init_method, main, args)
    except Exception as error:
        # Sent back whole, so that the launcher raises the same type (a bad argument stays
        # a one-line error on the command line, not a spawn failure).
        errors.put(error)
        raise


def launch(main: Callable[..., Any], *args: Any, nproc: int) -> Any:
    """Run ``main(*args)`` in a process group of ``nproc`` processes; rank 0's result back.

    Under ``torchrun`` this process joins the group the environment describes (``nproc``
    must then be its ``WORLD_SIZE``). Otherwise, ``nproc`` 1 runs ``main`` here, without a
    group, and ``nproc`` > 1 spawns that many processes on this machine (a free local port)
    and returns None once they all finished; an exception of one of them is raised here, as
    it was raised there. ``main`` and ``args`` must pickle.

    Raises
    ------
    ArgumentValueError
        If ``nproc`` is outside [1, :data:`MAX_PROCESSES`], or differs from torchrun's
        ``WORLD_SIZE``.
    """
    check_integer(nproc, "nproc", minimum=1, maximum=MAX_PROCESSES)
    if launched_by_torchrun():
        world_size = int(os.environ["WORLD_SIZE"])
        if nproc not in (1, world_size):
            raise ArgumentValueError(
                f"--nproc {nproc} but torchrun started {world_size} processes "
                "(leave --nproc out under torchrun)"
            )
        return _run_in_group(int(os.environ["RANK"]), world_size, "env://", main, args)
    if nproc == 1:
        return main(*args)
    import torch.multiprocessing as mp

    init_method = f"tcp://127.0.0.1:{_free_port()}"
    errors = mp.get_context("spawn").SimpleQueue()
    try:
        mp.spawn(_spawned, args=(nproc, init_method, main, args, errors), nprocs=nproc)
    except mp.ProcessRaisedException:
        if not errors.empty():
            raise errors.get() from None
        raise
    return None
