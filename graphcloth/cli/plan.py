"""``graphcloth plan fold|flatten|pick ...``: fold, flatten and pick plans from images."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from graphcloth.cli.plan_pick import add_pick_parser
from graphcloth.draw import draw_graph, draw_plan
from graphcloth.garments.categories import CATEGORIES
from graphcloth.io import check_output_path, read_image, write_image
from graphcloth.masks import load_mask
from graphcloth.planning import flatten_plan_from_images, fold_plan_from_image


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("plan", help="fold, flatten or pick plan from garment images")
    kinds = parser.add_subparsers(dest="plan_kind", required=True, metavar="KIND")

    fold = kinds.add_parser("fold", help="fold plan over the skeleton graph of one image")
    fold.add_argument("image", help="RGB image of one garment (or a mask image with --mask)")
    fold.add_argument(
        "--category",
        choices=CATEGORIES,
        metavar="CATEGORY",
        help="garment category (default: found from the mask)",
    )
    fold.add_argument(
        "--accept-doubtful-mask",
        action="store_true",
        help="plan even when the garment mask is doubtful (the plan lists the doubts)",
    )
    fold.add_argument(
        "--category-from",
        choices=("mask", "simclr"),
        default="mask",
        help="classifier that finds the category: the mask MLP (default) or the SimCLR"
        " encoder's (graphcloth.learn.category_encoder)",
    )
    fold.add_argument("--mask", action="store_true", help="IMAGE is a binary mask image")
    fold.add_argument("--out", required=True, help="plan JSON to write")
    fold.add_argument("--viz", help="PNG overlay to write")
    fold.set_defaults(func=run_fold)

    flatten = kinds.add_parser("flatten", help="flatten plan from a current to a target image")
    flatten.add_argument("current", help="image of the garment as it lies now")
    flatten.add_argument("target", help="image of the garment lying flat (the target)")
    flatten.add_argument("--mask", action="store_true", help="both images are binary masks")
    flatten.add_argument("--nodes", type=int, default=64, help="contour nodes (default 64)")
    flatten.add_argument("--max-steps", type=int, default=4, help="at most this many steps")
    flatten.add_argument(
        "--category", choices=CATEGORIES, metavar="CATEGORY", help="garment category stored"
    )
    flatten.add_argument("--out", required=True, help="plan JSON to write")
    flatten.add_argument("--viz", help="PNG overlay to write")
    flatten.set_defaults(func=run_flatten)

    add_pick_parser(kinds)


def _read(path: str, is_mask: bool) -> np.ndarray:
    return load_mask(path) if is_mask else read_image(path)


def output_paths(args: argparse.Namespace) -> tuple[Path, Path | None]:
    """``--out`` and ``--viz`` checked before any work (:func:`graphcloth.io.check_output_path`)."""
    out = check_output_path(args.out, name="--out")
    viz = None if args.viz is None else check_output_path(args.viz, name="--viz", image=True)
    return out, viz


def run_fold(args: argparse.Namespace) -> int:
    out, viz = output_paths(args)
    image = _read(args.image, args.mask)
    category_model = None
    if args.category_from == "simclr":
        from graphcloth.learn.category_encoder import load_encoder_classifier

        category_model = load_encoder_classifier()
    result = fold_plan_from_image(
        image,
        category=args.category,
        accept_doubtful_mask=args.accept_doubtful_mask,
        category_model=category_model,
    )
    out.write_text(json.dumps(result.to_json(), indent=1))
    for doubt in result.doubts:
        print(f"graphcloth: warning: {doubt}", file=sys.stderr)
    if viz is not None:
        write_image(draw_plan(image, result.plan, result.skeleton), viz)
    print(f"fold plan: {len(result.plan)} steps")
    return 0


def run_flatten(args: argparse.Namespace) -> int:
    out, viz = output_paths(args)
    current, target = _read(args.current, args.mask), _read(args.target, args.mask)
    result = flatten_plan_from_images(
        current, target, n_nodes=args.nodes, max_steps=args.max_steps, category=args.category
    )
    result.plan.save(out)
    if viz is not None:
        # Target contour in the background, current contour and the steps on top.
        canvas = draw_graph(
            current,
            result.target,
            label_nodes=False,
            node_colour=(160, 160, 160),
            edge_colour=(160, 160, 160),
        )
        write_image(draw_plan(canvas, result.plan, result.current), viz)
    print(f"flatten plan: {len(result.plan)} steps")
    return 0
