"""``graphcloth graph IMAGE --kind skeleton|contour --out G.json --viz G.png``."""

from __future__ import annotations

import argparse

from graphcloth.draw import draw_graph
from graphcloth.graphs import contour_graph, save_graph, skeleton_graph
from graphcloth.io import read_image, write_image
from graphcloth.masks import garment_mask, load_mask


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("graph", help="skeleton or contour graph of a garment image")
    parser.add_argument("image", help="RGB image of one garment (or a mask image with --mask)")
    parser.add_argument("--kind", choices=("skeleton", "contour"), default="skeleton")
    parser.add_argument("--mask", action="store_true", help="IMAGE is a binary mask image")
    parser.add_argument("--nodes", type=int, default=64, help="contour nodes (default 64)")
    parser.add_argument("--inner-spacing", type=float, help="skeleton inner-node spacing (px)")
    parser.add_argument("--category", help="garment category stored in the graph")
    parser.add_argument("--out", required=True, help="graph JSON to write")
    parser.add_argument("--viz", help="PNG overlay to write")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    image = load_mask(args.image) if args.mask else read_image(args.image)
    mask = image if args.mask else garment_mask(image)
    if args.kind == "skeleton":
        graph = skeleton_graph(mask, inner_spacing=args.inner_spacing, category=args.category)
    else:
        graph = contour_graph(mask, n_nodes=args.nodes, category=args.category)
    save_graph(graph, args.out)
    if args.viz:
        write_image(draw_graph(image, graph), args.viz)
    print(f"{args.kind} graph: {graph.number_of_nodes()} nodes, {graph.number_of_edges()} edges")
    return 0
