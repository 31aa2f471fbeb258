"""How all views of an item decide its category; Canny edges of dark items."""

import numpy as np
import pytest

from graphcloth.sorting.features import ITEM_RULES, classify_items, describe_silhouette

LABELS = np.array(["a", "a", "b", "b"])


def test_one_odd_view_decides_the_closest_rule_but_not_summed_or_vote():
    # three views close to category a (0.3), one view very close to a b entry (0.1) and far
    # from a
    distance = np.array(
        [
            [0.3, 0.9, 0.8, 0.9],
            [0.9, 0.3, 0.8, 0.8],
            [0.3, 0.8, 0.9, 0.9],
            [1.0, 1.0, 0.1, 0.9],
        ]
    )
    groups = ["x"] * 4
    assert classify_items(distance, LABELS, groups, rule="closest")[0] == "b"
    assert classify_items(distance, LABELS, groups, rule="summed")[0] == "a"
    assert classify_items(distance, LABELS, groups, rule="vote")[0] == "a"


def test_summed_rule_weighs_how_far_each_view_is_and_vote_breaks_ties_by_it():
    # two views each; votes tie 1-1, the sums say b (0.2 + 0.5 < 0.4 + 0.45)
    distance = np.array([[0.4, 0.9, 0.5, 0.9], [0.9, 0.45, 0.2, 0.9]])
    assert classify_items(distance, LABELS, ["x", "x"], rule="summed")[0] == "b"
    assert classify_items(distance, LABELS, ["x", "x"], rule="vote")[0] == "b"
    # items come out in order of first appearance, one label each
    two = classify_items(
        np.vstack([distance, distance[:, [2, 3, 0, 1]]]), LABELS, ["p", "p", "q", "q"],
        rule="summed",
    )  # fmt: skip
    assert list(two) == ["b", "a"]


def test_rules_respect_exclusions_and_refuse_unknown_names():
    distance = np.array([[0.1, 0.9, 0.5, 0.6]])
    exclude = np.array([[True, False, False, False]])
    for rule in ITEM_RULES:
        assert classify_items(distance, LABELS, ["x"], rule=rule, exclude=exclude)[0] == "b"
    with pytest.raises(ValueError, match="rule"):
        classify_items(distance, LABELS, ["x"], rule="mean")


def test_a_dark_item_on_the_black_background_still_has_canny_edges():
    mask = np.zeros((48, 48), dtype=bool)
    mask[10:38, 14:30] = True
    grey = np.where(mask, 6, 0).astype(np.uint8)  # nearly black cloth
    descriptor = describe_silhouette(mask, grey=grey)
    # its outline is found, about as well as from the mask alone
    assert len(descriptor.canny_edges) >= 80  # the 28 x 16 box has 84 border pixels
    outline = describe_silhouette(mask)
    assert len(descriptor.canny_edges) == pytest.approx(len(outline.canny_edges), rel=0.2)
