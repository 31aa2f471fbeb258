"""The rescaled all-views rule: the two nearest categories re-decided on their own scales."""

import numpy as np
import pytest

from graphcloth.sorting.features import classify_items, combined_distance, feature_scale
from graphcloth.sorting.rescaled import rescaled_items

# (category, x, y) per item, two views each (x jittered by +-0.05 between the views):
# x tells every category apart (two large ones at 1000 and 2000, two small ones at 0 and 3),
# y is a nuisance that does not follow the small categories. Over the whole database x's robust
# maximum is set by large-vs-small pairs (~2000), so the small categories' 3 units of x weigh
# less than y's differences; between the two small categories alone x's scale is ~3.
ITEMS = [
    ("large", 1000.0, 0.5), ("large", 1000.0, 0.5), ("larger", 2000.0, 0.55),
    ("larger", 2000.0, 0.55), ("small", 0.0, 0.0), ("small", 0.0, 0.2),
    ("smaller", 3.0, 0.1), ("smaller", 3.0, 0.3),
]  # fmt: skip


def _features():
    x, y, labels, groups = [], [], [], []
    for k, (category, xi, yi) in enumerate(ITEMS):
        for jitter in (-0.05, 0.05):
            x.append(xi + jitter)
            y.append(yi)
            labels.append(category)
            groups.append(f"{category}/{k}")
    x, y = np.array(x), np.array(y)
    f = np.stack([np.abs(x[:, None] - x[None]), np.abs(y[:, None] - y[None])], axis=-1)
    return f, np.array(labels, dtype=object), np.array(groups)


def test_rescaling_over_the_two_nearest_categories_separates_the_small_ones():
    f, labels, groups = _features()
    same_item = groups[:, None] == groups[None]
    truth = labels[::2]
    summed = classify_items(
        combined_distance(f, feature_scale(f), (1.0, 1.0)), labels, groups, rule="summed",
        exclude=same_item,
    )  # fmt: skip
    rescaled = rescaled_items(f, f, labels, groups, (1.0, 1.0), exclude=same_item)
    # the global scale lets y decide between the small categories: their items swap
    assert list(summed[4:]) == ["smaller", "smaller", "small", "small"]
    assert list(rescaled) == list(truth)
    # with x alone, one scale or another does not change an argmin: both rules agree
    alone = rescaled_items(f, f, labels, groups, (1.0, 0.0), exclude=same_item)
    assert list(alone) == list(truth)


def test_keeping_every_category_is_the_summed_rule_and_the_refusals():
    f, labels, groups = _features()
    train = np.arange(len(labels)) % 4 < 2  # the first item of each category
    query, database = f[np.ix_(~train, train)], f[np.ix_(train, train)]
    args = (labels[train], groups[~train], (1.0, 1.0))
    # kept categories = all of them: the local scale is the global one, the rule is summed
    summed = classify_items(
        combined_distance(query, feature_scale(database), (1.0, 1.0)), labels[train],
        groups[~train], rule="summed",
    )  # fmt: skip
    assert list(rescaled_items(query, database, *args, candidates=4)) == list(summed)
    with pytest.raises(ValueError, match="candidates"):
        rescaled_items(f, f, labels, groups, (1.0, 1.0), candidates=1)
    with pytest.raises(ValueError, match="shape"):
        rescaled_items(f, f, labels, groups, (1.0, 1.0), exclude=np.zeros((2, 2), bool))
    # an item whose candidates keep a single database view has no pair to scale over
    one = np.ones((2, 2, 2))
    with pytest.raises(ValueError, match="two"):
        rescaled_items(one, one, ["a", "b"], ["q", "q"], (1.0, 1.0), exclude=np.eye(2) > 0)


def test_classify_views_by_the_rescaled_rule_finds_a_planted_duplicate_item():
    from graphcloth.sorting.classify import classify_views
    from graphcloth.sorting.experiment import SilhouetteSet

    r, c = np.mgrid[:40, :40]
    masks, labels = [], []
    for category, (a, b) in {"tall": (16, 5), "round": (11, 11), "wide": (6, 15)}.items():
        for grow in (0.0, 1.0):
            masks.append(((r - 20) / (a + grow)) ** 2 + ((c - 20) / (b + grow)) ** 2 <= 1)
            labels.append(category)
    masks = np.stack(masks)
    database = SilhouetteSet(
        masks=masks, greys=masks.astype(np.uint8) * 180, categories=np.array(labels),
        items=np.array([f"{label}/0" for label in labels]), seconds_per_item=0.0,
    )  # fmt: skip
    views = masks[2:4]  # the two "round" silhouettes
    found = classify_views(views, database.greys[2:4], database, rule="rescaled")
    assert found.predicted == "round" and found.view_predictions == ["round", "round"]
    with pytest.raises(ValueError, match="rule"):
        classify_views(views, database.greys[2:4], database, rule="mean")


def test_pair_weights_decide_their_pair_and_leave_the_others():
    f, labels, groups = _features()
    same_item = groups[:, None] == groups[None]
    truth = labels[::2]
    # y alone swaps the small categories' items (it does not follow them) ...
    y_only = rescaled_items(f, f, labels, groups, (0.0, 1.0), exclude=same_item)
    assert list(y_only[4:]) == ["smaller", "smaller", "small", "small"]
    # ... x in their decision alone sorts them, and the large ones' decision stays y's
    x_for_small = {frozenset({"small", "smaller"}): (1.0, 0.0)}
    paired = rescaled_items(
        f, f, labels, groups, (0.0, 1.0), exclude=same_item, pair_weights=x_for_small
    )
    assert list(paired) == list(truth)
    assert list(paired[:4]) == list(y_only[:4])
    # a pair that is never an item's two candidates changes nothing
    unused = {frozenset({"large", "small"}): (1.0, 0.0)}
    assert list(
        rescaled_items(f, f, labels, groups, (0.0, 1.0), exclude=same_item, pair_weights=unused)
    ) == list(y_only)
    for bad in ({frozenset({"small"}): (1.0, 0.0)}, {frozenset({"small", "smaller"}): (1.0,)}):
        with pytest.raises(ValueError, match="pair weights"):
            rescaled_items(f, f, labels, groups, (1.0, 1.0), pair_weights=bad)
