"""``graphcloth graph IMAGE --kind skeleton|contour --out G.json --viz G.png``."""

from __future__ import annotations

import argparse

from graphcloth.cli import UsageError
from graphcloth.draw import draw_graph
from graphcloth.garments.categories import CATEGORIES
from graphcloth.graphs import contour_graph, save_graph, skeleton_graph
from graphcloth.io import check_output_path, read_image, write_image
from graphcloth.masks import garment_mask, load_mask

#: Contour nodes when ``--nodes`` is not given.
DEFAULT_CONTOUR_NODES = 64


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("graph", help="skeleton or contour graph of a garment image")
    parser.add_argument("image", help="RGB image of one garment (or a mask image with --mask)")
    parser.add_argument("--kind", choices=("skeleton", "contour"), default="skeleton")
    parser.add_argument("--mask", action="store_true", help="IMAGE is a binary mask image")
    parser.add_argument(
        "--nodes", type=int, help=f"contour nodes (default {DEFAULT_CONTOUR_NODES}; contour only)"
    )
    parser.add_argument(
        "--inner-spacing", type=float, help="skeleton inner-node spacing (px; skeleton only)"
    )
    parser.add_argument(
        "--category", choices=CATEGORIES, metavar="CATEGORY", help="garment category stored"
    )
    parser.add_argument("--out", required=True, help="graph JSON to write")
    parser.add_argument("--viz", help="PNG overlay to write")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.kind == "skeleton" and args.nodes is not None:
        raise UsageError("--nodes sets the contour's nodes: use it with --kind contour")
    if args.kind == "contour" and args.inner_spacing is not None:
        raise UsageError("--inner-spacing sets the skeleton's nodes: use it with --kind skeleton")
    out = check_output_path(args.out, name="--out")
    viz = None if args.viz is None else check_output_path(args.viz, name="--viz", image=True)
    image = load_mask(args.image) if args.mask else read_image(args.image)
    mask = image if args.mask else garment_mask(image)
    if args.kind == "skeleton":
        graph = skeleton_graph(mask, inner_spacing=args.inner_spacing, category=args.category)
    else:
        nodes = DEFAULT_CONTOUR_NODES if args.nodes is None else args.nodes
        graph = contour_graph(mask, n_nodes=nodes, category=args.category)
    save_graph(graph, out)
    if viz is not None:
        write_image(draw_graph(image, graph), viz)
    print(f"{args.kind} graph: {graph.number_of_nodes()} nodes, {graph.number_of_edges()} edges")
    return 0
