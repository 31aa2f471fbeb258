"""``graphcloth train mvgrl|simclr|encoder|category|mask-model``: train an encoder (MVGRL or
SimCLR on the synthetic Rep-fashion dataset, the segmentation ViT on pile images), the category
classifier or the learned photograph mask; the encoders train in one process or, with
``--nproc N`` or under ``torchrun``, with DistributedDataParallel
(:mod:`graphcloth.learn.distributed`)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from robots.checks import ArgumentValueError

GRAPH_KINDS = ("skeleton", "contour")
IMAGE_INPUTS = ("rgb", "masked", "binary")


def default_data_root() -> Path:
    """Where the processed synthetic dataset is cached unless ``--data`` says otherwise."""
    from platformdirs import user_cache_dir

    return Path(user_cache_dir("graphcloth")) / "rep_fashion"


def _common(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--data", type=Path, default=None, help="dataset cache folder")
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument("--per-category", type=int, default=None, help="garments per category")
    parser.add_argument("--epochs", type=int, default=None)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--quick", action="store_true", help="small dataset and short training")
    add_process_options(parser)
    add_threads_option(parser)


def add_process_options(parser: argparse.ArgumentParser) -> None:
    """``--resume`` and ``--nproc``, for every command that trains on the shared loop."""
    parser.add_argument("--resume", action="store_true", help="continue from OUT/checkpoint.pt")
    parser.add_argument(
        "--nproc",
        type=int,
        default=1,
        help="training processes on this machine (DistributedDataParallel: gloo on CPU, NCCL "
        "on GPUs); under torchrun, leave it out. The global batch size stays the config's",
    )


def add_threads_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--threads",
        type=int,
        default=1,
        help="torch CPU threads (default 1: small graph batches gain little from more, and "
        "extra threads slow down on a busy machine)",
    )


def set_threads(args: argparse.Namespace) -> None:
    """Apply ``--threads``."""
    import torch

    if args.threads < 1:
        raise ArgumentValueError(f"--threads must be >= 1, got {args.threads}")
    torch.set_num_threads(args.threads)


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``train mvgrl``, ``train simclr``, ``train encoder``, ``train category`` and
    ``train mask-model``."""
    train = subparsers.add_parser("train", help="train MVGRL or SimCLR encoders")
    commands = train.add_subparsers(dest="train_command", required=True, metavar="MODEL")
    mvgrl = commands.add_parser("mvgrl", help="MVGRL on skeleton or contour graphs")
    mvgrl.add_argument("--graph", choices=GRAPH_KINDS, required=True)
    mvgrl.add_argument(
        "--structure",
        choices=("none", "ppr", "heat", "leaf"),
        default="ppr",
        help="structure augmentation of view b",
    )
    mvgrl.add_argument(
        "--features",
        default="perturb,hflip",
        help="comma-separated feature augmentations (perturb, hflip, vflip) or ''",
    )
    mvgrl.add_argument("--feature-view", choices=("a", "b"), default="a")
    _common(mvgrl)
    mvgrl.set_defaults(func=run_mvgrl)
    simclr = commands.add_parser("simclr", help="SimCLR on RGB, masked RGB or binary images")
    simclr.add_argument("--input", choices=IMAGE_INPUTS, required=True)
    _common(simclr)
    simclr.set_defaults(func=run_simclr)
    encoder = commands.add_parser(
        "encoder", help="self-supervised ViT patch encoder on pile images (safetensors)"
    )
    encoder.add_argument("--out", type=Path, required=True, help="output folder")
    encoder.add_argument(
        "--arch",
        choices=("quick", "vit-s16"),
        default="quick",
        help="ViT shape: quick (128 wide, 4 blocks) or the full ViT-S/16",
    )
    encoder.add_argument("--epochs", type=int, default=None)
    from graphcloth.cli.segment import _scene_options

    _scene_options(encoder)
    add_process_options(encoder)
    encoder.set_defaults(func=run_encoder)
    category = commands.add_parser(
        "category",
        help="the classifiers that find a garment's category and up direction: the mask"
        " classifier, or the SimCLR encoder classifier (--representation simclr)",
    )
    category.add_argument(
        "--out", type=Path, default=None, help="weights to write (default: the shipped file)"
    )
    category.add_argument(
        "--representation",
        choices=("mask", "simclr", "pair"),
        default="mask",
        help="mask: the MLP on canonical mask views (finds up too); simclr: the binary-image"
        " SimCLR encoder and a linear classifier on its features; pair: the MLP that tells a"
        " long sleeve top from long sleeve outwear (graphcloth.category_pair)",
    )
    category.add_argument(
        "--per-category",
        type=int,
        default=None,
        help="garments per category (default: 700 for mask, 150 for simclr; pair: per"
        " category and state, 1500)",
    )
    category.add_argument("--epochs", type=int, default=12, help="SimCLR epochs (simclr only)")
    category.add_argument("--seed", type=int, default=0)
    category.set_defaults(func=run_category)
    mask_model = commands.add_parser(
        "mask-model",
        help="the learned photograph mask (graphcloth.mask_model): a small U-Net on corrupted"
        " renderings, one thread",
    )
    mask_model.add_argument(
        "--out", type=Path, default=None, help="weights to write (default: the shipped file)"
    )
    mask_model.add_argument("--steps", type=int, default=3000, help="optimiser steps")
    mask_model.add_argument("--garments", type=int, default=3000, help="training garments")
    mask_model.add_argument("--seed", type=int, default=0)
    mask_model.set_defaults(func=run_mask_model)


def _size(args: argparse.Namespace):
    from dataclasses import replace

    from graphcloth.learn.experiments import FULL, QUICK

    size = QUICK if args.quick else FULL
    if args.per_category is not None:
        size = replace(size, per_category=args.per_category)
    if args.epochs is not None:
        if args.epochs < 1:
            raise ArgumentValueError(f"--epochs must be >= 1, got {args.epochs}")
        size = replace(
            size,
            mvgrl=replace(size.mvgrl, epochs=args.epochs),
            simclr=replace(size.simclr, epochs=args.epochs),
        )
    return size


def _write(out: Path, model, config: dict, losses: list[float], scores) -> None:
    from graphcloth.learn.checkpoints import save_weights

    save_weights(out / "model.safetensors", model, config=config)
    report = {
        "config": config,
        "losses": losses,
        "linear": {"top1": scores.linear.top1, "top5": scores.linear.top5},
        "knn": {"top1": scores.knn.top1, "top5": scores.knn.top5},
    }
    (out / "metrics.json").write_text(json.dumps(report, indent=2, default=str))
    print(
        f"linear top-1 {100 * scores.linear.top1:.1f}% top-5 {100 * scores.linear.top5:.1f}% | "
        f"k-NN top-1 {100 * scores.knn.top1:.1f}% top-5 {100 * scores.knn.top5:.1f}%"
    )
    print(f"wrote {out / 'model.safetensors'} and {out / 'metrics.json'}")


def run_mvgrl(args: argparse.Namespace) -> int:
    """``train mvgrl``: in this process, or in ``--nproc`` (or torchrun's) processes."""
    from graphcloth.learn.distributed import launch

    launch(_train_mvgrl, args, nproc=args.nproc)
    return 0


def _train_mvgrl(args: argparse.Namespace) -> None:
    from dataclasses import replace

    from graphcloth.learn.distributed import is_main_process
    from graphcloth.learn.experiments import evaluation_splits, score_embeddings
    from graphcloth.learn.mvgrl_training import embed_graphs, graph_views, train_mvgrl
    from graphcloth.learn.views import ViewSpec

    set_threads(args)
    size = _size(args)
    features = tuple(name for name in args.features.split(",") if name)
    views = ViewSpec(structure=args.structure, features=features, feature_view=args.feature_view)
    config = replace(size.mvgrl, views=views)
    collection = _collection(args, size)
    main = is_main_process()
    pairs = graph_views(collection.graphs(args.graph), config, progress=main)
    trained = train_mvgrl(
        pairs, config, rng=args.seed, checkpoint=args.out / "checkpoint.pt", resume=args.resume
    )
    if main:
        splits = evaluation_splits(collection, fraction=size.validation_fraction, rng=args.seed)
        scores = score_embeddings(embed_graphs(trained.model, pairs), splits)
        record = {**config.as_dict(), "graph": args.graph, "seed": args.seed}
        _write(args.out, trained.model, record, trained.losses, scores)


def run_simclr(args: argparse.Namespace) -> int:
    """``train simclr``: in this process, or in ``--nproc`` (or torchrun's) processes."""
    from graphcloth.learn.distributed import launch

    launch(_train_simclr, args, nproc=args.nproc)
    return 0


def _train_simclr(args: argparse.Namespace) -> None:
    from graphcloth.learn.distributed import is_main_process
    from graphcloth.learn.experiments import evaluation_splits, score_embeddings
    from graphcloth.learn.simclr_training import embed_images, image_inputs, train_simclr

    set_threads(args)
    size = _size(args)
    config = size.simclr
    collection = _collection(args, size)
    inputs = image_inputs(collection.images, collection.masks, args.input, size=config.image_size)
    trained = train_simclr(
        inputs, config, rng=args.seed, checkpoint=args.out / "checkpoint.pt", resume=args.resume
    )
    if is_main_process():
        splits = evaluation_splits(collection, fraction=size.validation_fraction, rng=args.seed)
        scores = score_embeddings(embed_images(trained.model, inputs), splits)
        record = {**config.as_dict(), "input": args.input, "seed": args.seed}
        _write(args.out, trained.model, record, trained.losses, scores)


def run_encoder(args: argparse.Namespace) -> int:
    """``train encoder``: in this process, or in ``--nproc`` (or torchrun's) processes."""
    from graphcloth.learn.distributed import launch

    launch(_train_encoder, args, nproc=args.nproc)
    return 0


def _train_encoder(args: argparse.Namespace) -> None:
    from graphcloth.cli.segment import _scenes
    from graphcloth.learn.distributed import is_main_process
    from graphcloth.segment.encoder import VIT_CONFIGS
    from graphcloth.segment.experiment import FULL, QUICK
    from graphcloth.segment.pretrain import PretrainConfig, pretrain_encoder, save_encoder

    set_threads(args)
    size = QUICK if args.quick else FULL
    config = PretrainConfig(epochs=args.epochs or size.pretrain_epochs)
    train, _, source = _scenes(args, size)
    main = is_main_process()
    if main:
        args.out.mkdir(parents=True, exist_ok=True)
    encoder, losses = pretrain_encoder(
        [scene.rgb for scene in train],
        encoder_config=VIT_CONFIGS[args.arch],
        config=config,
        rng=args.seed,
        checkpoint=args.out / "checkpoint.pt",
        resume=args.resume,
        progress=main,
    )
    if main:
        save_encoder(args.out / "encoder.safetensors", encoder, losses=losses)
        print(
            f"encoder ({source}, {len(train)} images): loss {losses[0]:.3f} -> "
            f"{losses[-1]:.3f}; wrote {args.out / 'encoder.safetensors'}"
        )


def _collection(args: argparse.Namespace, size):
    """The dataset, made (and cached) by rank 0 before the other processes load it."""
    from graphcloth.datasets.synthetic_rep_fashion import rep_fashion
    from graphcloth.learn.distributed import main_process_first

    with main_process_first():
        args.out.mkdir(parents=True, exist_ok=True)
        return rep_fashion(
            args.data or default_data_root(), per_category=size.per_category, rng=args.seed
        )


def run_mask_model(args: argparse.Namespace) -> int:
    """Retrain the learned mask network; ``--seed 0`` with the defaults reproduces the
    shipped weights (one thread)."""
    import torch

    from graphcloth.mask_model import DEFAULT_MASK_WEIGHTS, save_mask_network, train_mask_network

    torch.set_num_threads(1)  # the shipped file was trained on one thread
    out = args.out or DEFAULT_MASK_WEIGHTS
    network = train_mask_network(seed=args.seed, n_garments=args.garments, steps=args.steps)
    save_mask_network(network, out)
    print(f"wrote {out}")
    return 0


def run_category(args: argparse.Namespace) -> int:
    """Retrain a category classifier; ``--seed 0`` reproduces the shipped weights."""
    if args.representation == "simclr":
        import torch

        from graphcloth.learn.category_encoder import ENCODER_WEIGHTS, train_encoder_classifier

        torch.set_num_threads(1)  # the shipped file was trained on one thread
        out = args.out or ENCODER_WEIGHTS
        per_category = 150 if args.per_category is None else args.per_category
        train_encoder_classifier(
            rng=args.seed, n_per_category=per_category, epochs=args.epochs, progress=True
        ).save(out)
        print(f"wrote {out}")
        return 0
    if args.representation == "pair":
        from graphcloth.category_pair import DEFAULT_PAIR_WEIGHTS, train_pair_classifier

        out = args.out or DEFAULT_PAIR_WEIGHTS
        per_state = 1500 if args.per_category is None else args.per_category
        # Two networks, seeded by --seed and the next seed (their log-odds averaged).
        seeds = (args.seed, args.seed + 1)
        train_pair_classifier(seeds=seeds, n_per_state=per_state).save(out)
        print(f"wrote {out}")
        return 0
    from graphcloth.category import DEFAULT_WEIGHTS, train_classifier

    out = args.out or DEFAULT_WEIGHTS
    per_category = 700 if args.per_category is None else args.per_category
    train_classifier(rng=args.seed, n_per_category=per_category).save(out)
    print(f"wrote {out}")
    return 0
