"""The laundry-sorting study's tables on silhouettes captured in simulation.

Items of six categories are hung in MuJoCo (:mod:`robots.hanging`), 2 views per grasp,
``grasps`` grasps per item; every view is described once
(:func:`graphcloth.sorting.features.describe_silhouette`) and the four features are computed
between all pairs. Protocols:

- *leave-one-out (image)*: each view against the other N - 1 (the study's 600); other views
  of the same item stay in the database, so this measures recall of seen items;
- *leave-one-item-out*: each view (or item) against the views of all other items;
- *train-test*: ``train_items`` items per category in the database, the rest as queries.

- *every train-test split*: the train-test protocol over every choice of ``train_items`` of
  the item indices (the same indices in every category; 10 splits of 3 out of 5), reported as
  the mean and the worst split, so that one split's luck (2 test items per category) shows.

"single view": one prediction per view; "all views": one per item from all its views, by the
study's rule (the category of the closest database view over all the item's views), by two
rules that let every view count (:func:`graphcloth.sorting.features.classify_items`:
distances to each category summed over the views; a vote of the views' 1-NN labels) and by
the summed rule re-decided between the two nearest categories with the features rescaled over
them (:func:`graphcloth.sorting.rescaled.rescaled_items`).
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass, field

import numpy as np

from graphcloth.sorting.extra import with_extra_features
from graphcloth.sorting.features import (
    COMBINATIONS,
    ITEM_RULES,
    SilhouetteDescriptor,
    classify_items,
    combined_distance,
    describe_silhouette,
    feature_scale,
    nearest_neighbour,
    pairwise_features,
)
from graphcloth.sorting.profile import PAIR_WEIGHTS
from graphcloth.sorting.rescaled import rescaled_items
from robots.checks import ArgumentValueError

SORTING_CATEGORIES: tuple[str, ...] = (
    "short-sleeve-top",
    "long-sleeve-top",
    "trousers",
    "shorts",
    "socks",
    "underwear",
)

#: Shortest mesh triangle side with :attr:`SortingSize.edges_across`, m (the 4 cm mesh of
#: ``sim sort --quick``; a 2 cm mesh of the socks and underwear, tried in the seventeenth
#: pass, sorted them worse: `docs/results/sorting.md`).
SMALLEST_EDGE = 0.04

# The study's figures (its best feature combination from one view; all 20 views).
STUDY_SINGLE_VIEW = 62.83
STUDY_ALL_VIEWS = 100.0
STUDY_SECONDS_PER_ITEM = 60.0


@dataclass(frozen=True)
class SortingSize:
    """How many items and views.

    Attributes
    ----------
    items_per_category : int
    grasps : int
        Grasps per item (2 views each; the study: 10).
    train_items : int
        Items per category in the train-test database (the study: 3 of 5).
    image_size : int
        Square silhouette side, pixels.
    edge_length : float
        Cloth mesh triangle side, m.
    categories : tuple of str
    scale : float
        Item size relative to the sampled full size (the cameras' framing scales with it).
    fit : float in (0, 1], optional
        Zoom each photograph onto the item, its bounding box's larger side filling this share
        of the image (:attr:`robots.silhouette_framing.SilhouetteFraming.fit`); None: the
        fixed framing.
    edges_across : int, optional
        Mesh an item with at least this many triangle sides across its larger flat extent
        (side ``extent / edges_across``, at most ``edge_length``, at least
        :data:`SMALLEST_EDGE`): small items are not drawn as a few coarse facets. None:
        ``edge_length`` for every item.
    """

    items_per_category: int
    grasps: int
    train_items: int
    image_size: int = 256
    edge_length: float = 0.08
    categories: tuple[str, ...] = field(default=SORTING_CATEGORIES)
    scale: float = 1.0
    fit: float | None = None
    edges_across: int | None = None

    def __post_init__(self) -> None:
        if self.edges_across is not None and self.edges_across < 1:
            raise ArgumentValueError(f"edges_across must be >= 1, got {self.edges_across}")
        if self.items_per_category < 2 or self.grasps < 1:
            raise ArgumentValueError(
                f"need >= 2 items per category and >= 1 grasp, got {self.items_per_category} "
                f"and {self.grasps}"
            )
        if not 1 <= self.train_items < self.items_per_category:
            raise ArgumentValueError(
                f"train_items must be in 1..{self.items_per_category - 1}, got {self.train_items}"
            )


def mesh_edge(size: SortingSize, outline: np.ndarray) -> float:
    """Mesh triangle side of one item, m (:attr:`SortingSize.edges_across`).

    ``outline``: the item's flat outline (P, 2), m, at ``size.scale``.
    """
    if size.edges_across is None:
        return size.edge_length
    extent = float(np.ptp(np.asarray(outline, dtype=float), axis=0).max())
    return min(size.edge_length, max(SMALLEST_EDGE, extent / size.edges_across))


FULL = SortingSize(items_per_category=5, grasps=10, train_items=3)
QUICK = SortingSize(items_per_category=2, grasps=2, train_items=1, image_size=96)


@dataclass(frozen=True)
class SilhouetteSet:
    """Captured silhouettes, one row per view.

    Attributes
    ----------
    masks : np.ndarray of bool, shape (N, S, S)
    greys : np.ndarray of uint8, shape (N, S, S)
    categories : np.ndarray of str, shape (N,)
    items : np.ndarray of str, shape (N,)
        ``"<category>/<k>"``.
    seconds_per_item : float
        Wall seconds of simulation and rendering per item.
    speeds : np.ndarray of float, shape (N,), optional
        Fastest vertex as each view was photographed, m/s (the swing left; NaN: unknown).
    pixel_sizes : np.ndarray of float, shape (N,), optional
        Side of one pixel of each view at the hanging point's distance, m, for a full-size
        item (:meth:`robots.silhouette_framing.SilhouetteFraming.pixel_size` at the view's
        zoom); None (sets stored before zooming): features in pixels.
    """

    masks: np.ndarray
    greys: np.ndarray
    categories: np.ndarray
    items: np.ndarray
    seconds_per_item: float
    speeds: np.ndarray | None = None
    pixel_sizes: np.ndarray | None = None

    def descriptors(self) -> list[SilhouetteDescriptor]:
        """Every view described (:func:`describe_silhouette`), sizes in mm where known."""
        sizes = np.ones(len(self.masks)) if self.pixel_sizes is None else 1e3 * self.pixel_sizes
        return [
            describe_silhouette(m, grey=g, pixel_size=float(s))
            for m, g, s in zip(self.masks, self.greys, sizes, strict=True)
        ]

    def save(self, path) -> None:
        """Write a compressed ``.npz``."""
        np.savez_compressed(
            path,
            masks=self.masks,
            greys=self.greys,
            categories=self.categories.astype(str),
            items=self.items.astype(str),
            seconds_per_item=self.seconds_per_item,
            speeds=np.full(len(self.masks), np.nan) if self.speeds is None else self.speeds,
            **({} if self.pixel_sizes is None else {"pixel_sizes": self.pixel_sizes}),
        )

    @classmethod
    def load(cls, path) -> SilhouetteSet:
        """Read what :meth:`save` wrote."""
        with np.load(path) as f:
            return cls(
                masks=f["masks"],
                greys=f["greys"],
                categories=f["categories"],
                items=f["items"],
                seconds_per_item=float(f["seconds_per_item"]),
                speeds=f["speeds"] if "speeds" in f.files else None,
                pixel_sizes=f["pixel_sizes"] if "pixel_sizes" in f.files else None,
            )


@dataclass(frozen=True)
class SortingRow:
    """One combination's accuracy under one protocol, percent (NaN: not measured).

    ``all_views`` is the study's rule (closest view), ``all_views_summed`` and
    ``all_views_vote`` the rules of :func:`~graphcloth.sorting.features.classify_items`,
    ``all_views_rescaled`` :func:`~graphcloth.sorting.rescaled.rescaled_items`.
    """

    protocol: str
    combination: str
    single_view: float
    all_views: float
    all_views_summed: float = float("nan")
    all_views_vote: float = float("nan")
    all_views_rescaled: float = float("nan")


#: (combination, all-views rule) pairs whose item confusion matrices are kept: the episode's
#: default and the rescaled rule on Combo B (chosen on seed 1's views, before seed 2).
#: With the hanging profile (:mod:`graphcloth.sorting.profile`), also its five choices.
CONFUSION_PAIRS: tuple[tuple[str, str], ...] = (
    ("Combo D", "summed"),
    ("Combo B", "rescaled"),
    ("Combo D + row width, fill", "rescaled"),
    ("Combo B + profile", "rescaled"),
    ("Combo B + profile + aspect", "rescaled"),
    ("Combo B + profile + middle", "rescaled"),
    ("Combo B + profile + middle + inscribed", "rescaled"),
    ("Combo B + profile + planar", "rescaled"),
    ("Combo B + profile + middle + inscribed + pair", "rescaled"),
)


@dataclass(frozen=True)
class SortingResult:
    """All rows, item confusion matrices, and the seconds the features and 1-NN took.

    Attributes
    ----------
    rows : list of SortingRow
    views, items : int
    feature_seconds : float
        Wall seconds of the descriptors, the features and every protocol's 1-NN.
    categories : tuple of str
        Order of the confusion matrices' rows (true) and columns (predicted).
    confusions : dict
        ``{protocol: {"<combination>, <rule>": (C, C) int array}}`` of items, for the
        :data:`CONFUSION_PAIRS` under every all-views protocol ("every train-test split (N
        together)": the items of all N splits).
    """

    rows: list[SortingRow]
    views: int
    items: int
    feature_seconds: float
    categories: tuple[str, ...] = ()
    confusions: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)

    def best(self, protocol: str, column: str) -> SortingRow:
        """The row of `protocol` with the highest `column` (a :class:`SortingRow` field)."""
        rows = [r for r in self.rows if r.protocol == protocol]
        if not rows:
            raise ArgumentValueError(f"no rows for protocol {protocol!r}")
        return max(rows, key=lambda r: np.nan_to_num(getattr(r, column), nan=-1.0))


@dataclass(frozen=True)
class _Measured:
    """One protocol: per combination (single, closest, summed, vote, rescaled) in percent, and
    the item confusion matrices of :data:`CONFUSION_PAIRS`."""

    accuracies: dict[str, tuple[float, ...]]
    confusions: dict[str, np.ndarray]


def _confusion(truth: np.ndarray, predicted: np.ndarray, categories: np.ndarray) -> np.ndarray:
    """(C, C) counts of items of true category i predicted as j."""
    index = {c: i for i, c in enumerate(categories.tolist())}
    matrix = np.zeros((len(categories), len(categories)), dtype=np.int64)
    np.add.at(matrix, ([index[t] for t in truth], [index[p] for p in predicted]), 1)
    return matrix


def _accuracies(
    combinations: dict[str, tuple[float, ...]],
    features: np.ndarray,
    database_features: np.ndarray,
    db_labels: np.ndarray,
    query_labels: np.ndarray,
    query_items: np.ndarray,
    exclude: np.ndarray | None,
    *,
    all_views: bool,
) -> _Measured:
    item_names, first = np.unique(query_items, return_index=True)
    item_truth = query_labels[np.sort(first)].astype(object)
    categories = np.unique(np.concatenate([db_labels, query_labels]).astype(str))
    scale = feature_scale(database_features)
    rules = (*ITEM_RULES, "rescaled")
    out, confusions = {}, {}
    for name, weights in combinations.items():
        distance = combined_distance(features, scale, weights)
        single = nearest_neighbour(distance, db_labels, exclude=exclude).accuracy(query_labels)
        many = [float("nan")] * len(rules)
        if all_views:
            predictions = [
                classify_items(distance, db_labels, query_items, rule=rule, exclude=exclude)
                for rule in ITEM_RULES
            ]
            predictions.append(
                rescaled_items(
                    features,
                    database_features,
                    db_labels,
                    query_items,
                    weights,
                    exclude=exclude,
                    pair_weights=PAIR_WEIGHTS.get(name),
                )
            )
            many = [100.0 * float(np.mean(p == item_truth)) for p in predictions]
            for pair in CONFUSION_PAIRS:
                if pair[0] == name:
                    predicted = predictions[rules.index(pair[1])]
                    confusions[", ".join(pair)] = _confusion(item_truth, predicted, categories)
        out[name] = (100.0 * single, *many)
    return _Measured(out, confusions)


def _train_test(
    combinations: dict[str, tuple[float, ...]],
    features: np.ndarray,
    labels: np.ndarray,
    items: np.ndarray,
    train: np.ndarray,
) -> _Measured:
    """:func:`_accuracies` with the views of ``train`` (bool, (N,)) as the database."""
    return _accuracies(
        combinations,
        features[np.ix_(~train, train)],
        features[np.ix_(train, train)],
        labels[train],
        labels[~train],
        items[~train],
        None,
        all_views=True,
    )


def sorting_experiment(
    silhouettes: SilhouetteSet,
    *,
    train_items: int,
    embeddings: np.ndarray | None = None,
    profile: bool = False,
) -> SortingResult:
    """Every protocol over every combination (see the module docstring).

    Parameters
    ----------
    silhouettes : SilhouetteSet
    train_items : int
        Items per category in the train-test database (the first ones of each category).
    embeddings : np.ndarray, shape (N, E), optional
        One embedding per view (:func:`graphcloth.sorting.embedding.contour_embeddings`):
        f5, their Euclidean distance, is added with the rows "MVGRL" (f5 alone) and
        "Combo B + MVGRL"; the study's combinations give it weight 0.
    profile : bool
        Add the hanging profile's item-level features
        (:mod:`graphcloth.sorting.profile`) with the rows of
        :data:`~graphcloth.sorting.profile.PROFILE_COMBINATIONS`.

    Raises
    ------
    ValueError
        If a category has no more than `train_items` items.
    """
    start = time.perf_counter()
    descriptors = silhouettes.descriptors()
    features = pairwise_features(descriptors, descriptors)
    combinations: dict[str, tuple[float, ...]] = dict(COMBINATIONS)
    labels, items = silhouettes.categories, silhouettes.items
    if profile:
        from graphcloth.sorting.profile import (
            PROFILE_COMBINATIONS,
            profile_features,
            view_profiles,
        )

        views = view_profiles(silhouettes.masks, silhouettes.pixel_sizes)
        features, combinations = with_extra_features(
            features, combinations, profile_features(views, items, views, items),
            PROFILE_COMBINATIONS,
        )  # fmt: skip
    if embeddings is not None:
        from graphcloth.sorting.embedding import embedding_distances

        if len(embeddings) != len(descriptors):
            raise ArgumentValueError(f"need {len(descriptors)} embeddings, got {len(embeddings)}")
        f5 = embedding_distances(embeddings, embeddings)
        features, combinations = with_extra_features(
            features, combinations, f5[..., None],
            {"MVGRL": (0.0, 0.0, 0.0, 0.0, 1.0), "Combo B + MVGRL": (1.0, 1.0, 0.0, 1.0, 1.0)},
        )  # fmt: skip
    rows = []
    same_image = np.eye(len(labels), dtype=bool)
    same_item = items[:, None] == items[None, :]
    protocols = {
        "leave-one-out (image)": _accuracies(
            combinations, features, features, labels, labels, items, same_image, all_views=False
        ),
        "leave-one-item-out": _accuracies(
            combinations, features, features, labels, labels, items, same_item, all_views=True
        ),
    }
    index = np.array([int(s.rsplit("/", 1)[1]) for s in items])
    train = index < train_items
    for category in np.unique(labels):
        if not np.any(~train & (labels == category)):
            raise ArgumentValueError(
                f"category {category!r} has no item beyond the {train_items} trained"
            )
    protocols[f"train-test ({train_items} items per category in training)"] = _train_test(
        combinations, features, labels, items, train
    )
    # every choice of the trained item indices; the first is the protocol above
    splits = [
        _train_test(combinations, features, labels, items, np.isin(index, chosen))
        for chosen in itertools.combinations(np.unique(index).tolist(), train_items)
    ]
    for what, reduce in (("mean", np.mean), ("worst", np.min)):
        protocols[f"every train-test split ({what} of {len(splits)})"] = _Measured(
            {
                name: tuple(reduce([split.accuracies[name] for split in splits], axis=0))
                for name in combinations
            },
            {},
        )
    confusions = {p: m.confusions for p, m in protocols.items() if m.confusions}
    confusions[f"every train-test split ({len(splits)} together)"] = {
        pair: sum(split.confusions[pair] for split in splits) for pair in splits[0].confusions
    }
    for protocol, measured in protocols.items():
        for name, (single, closest, summed, vote, rescaled) in measured.accuracies.items():
            rows.append(SortingRow(protocol, name, single, closest, summed, vote, rescaled))
    return SortingResult(
        rows=rows,
        views=len(labels),
        items=len(np.unique(items)),
        feature_seconds=time.perf_counter() - start,
        categories=tuple(np.unique(labels.astype(str)).tolist()),
        confusions=confusions,
    )
