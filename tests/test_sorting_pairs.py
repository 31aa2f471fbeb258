"""Per-pair weights of "+ pairs" on two small real cases from the tuning captures.

``tests/data/sorting_pairs.npz`` holds the hanging silhouettes of two query items and the two
items each is compared with (20 views an item, as captured by ``graphcloth experiment sorting
--seed S --fit 0.85 --edges-across 8``; masks downsampled by majority, pixel sizes scaled to
match, greys drawn from the masks): seed 14's short trousers/3 against its trousers/1 and
long-sleeve-top/0 (64 px), and seed 6's short socks/0 against its socks/2 and underwear/0
(128 px). Each was sorted wrong by the rule ("+ pair") in the tuning protocols.
"""

from pathlib import Path

import numpy as np
import pytest

from graphcloth.sorting.experiment import SilhouetteSet
from graphcloth.sorting.features import pairwise_features
from graphcloth.sorting.profile import (
    PAIR_WEIGHTS,
    PROFILE_COMBINATIONS,
    PROFILE_NAMES,
    profile_features,
    view_profiles,
)
from graphcloth.sorting.rescaled import rescaled_items

DATA = Path(__file__).parent / "data" / "sorting_pairs.npz"
RULE = "Combo B + profile + middle + inscribed + pair"
PAIRS = "Combo B + profile + middle + inscribed + pairs"


def _case(name: str, rename: dict[str, str] | None = None):
    """The case's features (query views against the database views, the database against
    itself), the database categories and the query's item names."""
    with np.load(DATA) as f:
        side = int(f[f"{name}_side"])
        masks = np.unpackbits(f[f"{name}_masks"], axis=-1, count=side).astype(bool)
        sizes, query = f[f"{name}_pixel_sizes"], f[f"{name}_query"]
        categories, items = f[f"{name}_categories"].astype(str), f[f"{name}_items"].astype(str)
    if rename:
        categories = np.array([rename.get(c, c) for c in categories])
    views = SilhouetteSet(masks, masks.astype(np.uint8) * 200, categories, items, 0.0,
                          pixel_sizes=sizes)  # fmt: skip
    descriptors = views.descriptors()
    profiles = view_profiles(views.masks, views.pixel_sizes)
    features = np.concatenate(
        [pairwise_features(descriptors, descriptors),
         profile_features(profiles, items, profiles, items)], axis=-1,
    )  # fmt: skip
    return features[np.ix_(query, ~query)], features[np.ix_(~query, ~query)], categories, query


def _decide(name: str, case: str, rename: dict[str, str] | None = None) -> str:
    queries, database, categories, query = _case(case, rename)
    (label,) = rescaled_items(
        queries, database, categories[~query], np.zeros(int(query.sum()), dtype=int),
        PROFILE_COMBINATIONS[name], pair_weights=PAIR_WEIGHTS[name],
    )  # fmt: skip
    return str(label)


def test_the_pairs_weights_change_the_rule_in_two_decisions_only():
    rule = np.array(PROFILE_COMBINATIONS[RULE])
    assert PROFILE_COMBINATIONS[PAIRS] == PROFILE_COMBINATIONS[RULE]
    changed = {
        frozenset(pair): [PROFILE_NAMES[k - 4] for k in np.flatnonzero(np.array(w) != rule)]
        for pair, w in PAIR_WEIGHTS[PAIRS].items()
    }
    assert changed == {
        frozenset({"socks", "underwear"}): ["width", "middle_widening"],
        frozenset({"trousers", "long-sleeve-top"}): ["middle_widening"],
    }
    middle = 4 + PROFILE_NAMES.index("middle_widening")
    assert PAIR_WEIGHTS[PAIRS][frozenset({"socks", "underwear"})][4] == 0.0
    assert PAIR_WEIGHTS[PAIRS][frozenset({"trousers", "long-sleeve-top"})][middle] > rule[middle]


@pytest.mark.parametrize(
    ("case", "truth", "wrong"),
    [("tl", "trousers", "long-sleeve-top"), ("su", "socks", "underwear")],
)
def test_a_real_item_the_rule_missorts_is_sorted_by_its_pair_weights(case, truth, wrong):
    # the short trousers hangs as wide for its length as a top, but its middle does not widen;
    # the short sock's width is an underwear's, its other measures a sock's
    assert _decide(RULE, case) == wrong
    assert _decide(PAIRS, case) == truth


def test_other_pairs_of_categories_are_decided_as_by_the_rule():
    # the same silhouettes named as a pair without weights of its own: the two rows agree
    rename = {"trousers": "shorts", "long-sleeve-top": "short-sleeve-top"}
    assert _decide(PAIRS, "tl", rename) == _decide(RULE, "tl", rename) == "short-sleeve-top"
