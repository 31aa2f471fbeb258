"""The photograph mask found on half the working image (``decide_size``): the mask of real
photographs kept, and images below twice that size left alone."""

import numpy as np

import graphcloth.photo_mask as photo_mask
from graphcloth.garments import sample_garment
from graphcloth.garments.photo import corrupt_photo


def _iou(a, b):
    return float((a & b).sum() / (a | b).sum())


def test_decided_smaller_keeps_the_mask_of_real_photographs():
    # 640 x 480 photographs: found at 160 x 120 (the default), placed at 320 x 240 and full
    # resolution, against found at 320 x 240.
    for seed, category in ((0, "short-sleeve-top"), (3, "trousers"), (6, "skirt")):
        garment = sample_garment(category, rng=seed, image_size=(640, 480))
        for kind in ("shadow", "noise"):
            image = corrupt_photo(garment.image, garment.mask, rng=1000 + seed, kinds=(kind,))
            working = photo_mask.estimate_garment_mask(image, decide_size=None)
            smaller = photo_mask.estimate_garment_mask(image)
            # Within 0.015 of the working image's IoU with the truth (0.945 on the trousers'
            # shadow, 0.998 on the top's), and nearly its mask.
            assert _iou(smaller.mask, garment.mask) >= _iou(working.mask, garment.mask) - 0.015
            assert _iou(smaller.mask, working.mask) >= 0.97
            assert smaller.doubtful == working.doubtful


def test_decide_size_leaves_images_below_twice_it_alone():
    # A 160 x 160 photograph works at 160 pixels: nothing is found on a smaller image.
    garment = sample_garment("long-sleeve-top", rng=5, image_size=(160, 160))
    image = corrupt_photo(garment.image, garment.mask, rng=1005, kinds=("shadow",))
    working = photo_mask.estimate_garment_mask(image, decide_size=None)
    smaller = photo_mask.estimate_garment_mask(image)
    np.testing.assert_array_equal(smaller.mask, working.mask)
    assert smaller.confidence == working.confidence
