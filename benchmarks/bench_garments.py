"""Benchmark of the synthetic garment generator, per stage and per image size.

Peers measured in the same run: scikit-image's ``polygon2mask`` for the mask (against our
cv2.fillPoly-based ``fill_mask``), and the mask alone for the whole sample (how much the
shape, pose and rendering cost on top of rasterising the outline).

Run: ``python benchmarks/bench_garments.py [--quick]``.
"""

import argparse
import time

import numpy as np
from skimage.draw import polygon2mask

from graphcloth.garments import CATEGORIES, sample_garment, sample_shape
from graphcloth.garments.deform import sample_deformation
from graphcloth.garments.pose import apply_pose, sample_pose
from graphcloth.garments.render import fill_mask, render_garment


def _time_ms(function, repeats: int) -> np.ndarray:
    times = []
    for i in range(repeats):
        start = time.perf_counter()
        function(i)
        times.append(time.perf_counter() - start)
    return 1e3 * np.array(times)


def _report(name: str, ms: np.ndarray) -> float:
    median = float(np.median(ms))
    print(f"  {name:<34} median {median:7.3f} ms   p90 {np.percentile(ms, 90):7.3f} ms")
    return median


def bench_size(size: tuple[int, int], per_category: int) -> dict[str, float]:
    """Time every stage at one image size; print and return the medians (ms)."""
    n = per_category * len(CATEGORIES)
    print(f"image_size {size[0]}x{size[1]} (width x height), {n} samples")
    garments = [
        sample_garment(c, rng=s, image_size=size) for c in CATEGORIES for s in range(per_category)
    ]
    outlines = [g.outline for g in garments]

    def whole(i: int) -> None:
        sample_garment(CATEGORIES[i % len(CATEGORIES)], rng=i, image_size=size)

    def shape(i: int) -> None:
        sample_shape(CATEGORIES[i % len(CATEGORIES)], rng=i)

    def deform_and_pose(i: int) -> None:
        rng = np.random.default_rng(i)
        moved = sample_deformation(1.0, rng=rng)(garments[i].shape.outline)
        apply_pose(moved, sample_pose(moved, size, rng=rng, fill=0.75, max_rotation_deg=15.0))

    def mask(i: int) -> None:
        fill_mask(outlines[i], size)

    def peer_mask(i: int) -> None:
        polygon2mask((size[1], size[0]), outlines[i][:, ::-1])

    def render(i: int) -> None:
        render_garment(outlines[i], size, rng=np.random.default_rng(i))

    medians = {
        "sample_garment (all stages)": _report("sample_garment (all stages)", _time_ms(whole, n)),
        "sample_shape": _report("  sample_shape", _time_ms(shape, n)),
        "deformation + pose": _report("  deformation + pose", _time_ms(deform_and_pose, n)),
        "fill_mask": _report("  mask: fill_mask (cv2.fillPoly)", _time_ms(mask, n)),
        "polygon2mask": _report("  mask peer: skimage polygon2mask", _time_ms(peer_mask, n)),
        "render_garment": _report("  render_garment (incl. mask)", _time_ms(render, n)),
    }
    ratio_mask = medians["polygon2mask"] / medians["fill_mask"]
    ratio_whole = medians["sample_garment (all stages)"] / medians["polygon2mask"]
    print(f"  ratio skimage polygon2mask / fill_mask       {ratio_mask:6.2f}x")
    print(f"  ratio sample_garment / skimage polygon2mask  {ratio_whole:6.2f}x")
    return medians


def main(argv: list[str] | None = None) -> int:
    """Print per-stage medians and p90s and the ratios against the peers."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    args = parser.parse_args(argv)
    for size in [(160, 160), (640, 480)]:
        bench_size(size, 5 if args.quick else 30)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
