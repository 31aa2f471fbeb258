"""A second look at the one pair of categories the mask classifier mixes up most: long sleeve
tops and long sleeve outwear.

A long sleeve top lying with a shirt collar shows a band standing above its neck, as every
jacket does, and a jacket's hood covers its standing collar as a hooded top's does: the mask
classifier (:mod:`graphcloth.category`), trained on all 13 categories in every state, has
few such garments of each and took a fifth of collared tops for outwear and of hooded outwear
for tops (tuning seeds 200000-200139). This classifier sees the same 32 x 32 upright view
but is trained on the two categories alone, on many more of them in every state (two
networks from two seeds, their log-odds averaged), and says which of the two it is;
:func:`graphcloth.orientation.estimate_frame` adds its log-odds to the mask classifier's
where the mask classifier's category is one of the two. Shipped as
``graphcloth/data/category_pair_mlp.safetensors``; ``graphcloth train category
--representation pair --seed 0`` retrains it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from robots.checks import ArgumentValueError

__all__ = [
    "DEFAULT_PAIR_WEIGHTS",
    "PAIR",
    "PairClassifier",
    "PairNetwork",
    "load_pair_classifier",
    "train_pair_classifier",
]

#: The shipped pair classifier.
DEFAULT_PAIR_WEIGHTS = Path(__file__).parent / "data" / "category_pair_mlp.safetensors"
#: The two categories it tells apart, in the order of its probability's (first, second).
PAIR: tuple[str, str] = ("long-sleeve-top", "long-sleeve-outwear")


@dataclass(frozen=True, eq=False)
class PairNetwork:
    """A multilayer perceptron (ReLU hidden layers, one logistic output) over upright views.

    Attributes
    ----------
    weights : tuple of (n_in, n_out) float32 arrays
    biases : tuple of (n_out,) float32 arrays
        The last layer has one output: the log-odds of the pair's second category.
    """

    weights: tuple[np.ndarray, ...]
    biases: tuple[np.ndarray, ...]

    def log_odds(self, views: np.ndarray) -> np.ndarray:
        """Log-odds ``(N,)`` of the second category over the first for views ``(N, 32, 32)``."""
        x = np.asarray(views, np.float32).reshape(len(views), -1)
        for i, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            x = x @ w + b
            if i < len(self.weights) - 1:
                x = np.maximum(x, 0.0)
        return x[:, 0].astype(np.float64)


@dataclass(frozen=True, eq=False)
class PairClassifier:
    """Networks trained alike from different seeds; their log-odds are averaged (one
    network's quirks, such as taking one jacket with a sleeve folded under for a top, are
    not all of them).

    Attributes
    ----------
    categories : (str, str)
    networks : tuple of PairNetwork
    """

    categories: tuple[str, str]
    networks: tuple[PairNetwork, ...]

    def log_odds(self, views: np.ndarray) -> np.ndarray:
        """Mean log-odds ``(N,)`` of the second category over the first for upright views
        ``(N, 32, 32)`` (see :func:`graphcloth.orientation.canonical_view`)."""
        return np.mean([network.log_odds(views) for network in self.networks], axis=0)

    def save(self, path: str | Path) -> None:
        """Write the classifier as a safetensors file (its two categories in the metadata)."""
        from safetensors.numpy import save_file

        tensors = {}
        for m, network in enumerate(self.networks):
            tensors |= {f"net_{m}_weight_{i}": w for i, w in enumerate(network.weights)}
            tensors |= {f"net_{m}_bias_{i}": b for i, b in enumerate(network.biases)}
        save_file(tensors, str(path), metadata={"pair": ",".join(self.categories)})


def load_pair_classifier(path: str | Path | None = None) -> PairClassifier:
    """Read a classifier written by :meth:`PairClassifier.save` (``None``: the shipped one),
    once per modification time.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    robots.checks.ArgumentValueError
        If it is not a pair classifier file.
    """
    path = Path(path) if path is not None else DEFAULT_PAIR_WEIGHTS
    if not path.is_file():
        raise FileNotFoundError(f"no pair classifier weights at {path}")
    return _read(str(path.resolve()), path.stat().st_mtime_ns)


@lru_cache(maxsize=4)
def _read(path: str, mtime_ns: int) -> PairClassifier:
    """The classifier in ``path`` as it was at ``mtime_ns`` (the cache key)."""
    from safetensors import safe_open

    with safe_open(path, framework="numpy") as handle:
        metadata = handle.metadata() or {}
        pair = tuple(metadata.get("pair", "").split(","))
        if len(pair) != 2:
            raise ArgumentValueError(f"{path} is not a pair classifier file (no pair)")
        keys = set(handle.keys())
        networks = []
        while f"net_{len(networks)}_weight_0" in keys:
            m = len(networks)
            n_layers = sum(1 for key in keys if key.startswith(f"net_{m}_weight_"))
            weights = tuple(handle.get_tensor(f"net_{m}_weight_{i}") for i in range(n_layers))
            biases = tuple(handle.get_tensor(f"net_{m}_bias_{i}") for i in range(n_layers))
            if weights[-1].shape[1] != 1:
                raise ArgumentValueError(f"{path}: a network's last layer must have one output")
            # Denormal weights slow matrix products many times over, changing no output.
            weights = tuple(np.where(np.abs(w) < 1e-30, np.float32(0.0), w) for w in weights)
            for array in (*weights, *biases):
                array.flags.writeable = False
            networks.append(PairNetwork(weights, biases))
    if not networks:
        raise ArgumentValueError(f"{path}: no network in the file")
    return PairClassifier((pair[0], pair[1]), tuple(networks))


def pair_views(
    *,
    n_per_state: int,
    rng: int | np.random.Generator,
    jitter_deg: float = 6.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Upright views of garments of :data:`PAIR` in every state each can lie in, at their true
    up turned by up to ``jitter_deg`` degrees (as an estimated up is), each also mirrored.

    Returns
    -------
    views : (N, 32, 32) float32
    labels : (N,) int64
        1 for the second category of :data:`PAIR`.
    """
    from graphcloth.garments.shape import as_generator
    from graphcloth.garments.states import STATES, sample_lying_garment, state_applies
    from graphcloth.orientation import canonical_view, up_vector

    rng = as_generator(rng)
    views, labels = [], []
    for label, category in enumerate(PAIR):
        for state in (s for s in STATES if state_applies(category, s)):
            for _ in range(n_per_state):
                lying = sample_lying_garment(category, rng=rng, state=state)
                angle = np.rad2deg(np.arctan2(lying.up[0], -lying.up[1]))
                angle += rng.uniform(-jitter_deg, jitter_deg)
                view = canonical_view(lying.garment.mask, up_vector(angle))
                views += [view, view[:, ::-1]]
                labels += [label, label]
    return np.stack(views).astype(np.float32), np.array(labels, np.int64)


def train_pair_classifier(
    *,
    seeds: tuple[int, ...] = (0, 1),
    n_per_state: int = 1500,
    hidden: tuple[int, ...] = (256, 128),
    max_epochs: int = 60,
) -> PairClassifier:
    """Train the pair classifier: one network per seed (scikit-learn's MLP, Adam, early
    stopping), each on its own garments.

    Parameters
    ----------
    seeds : tuple of int
        Each seeds one network's garments, initialisation and batches.
    n_per_state : int
        Garments per category and state for each network (each gives 2 views).
    hidden : tuple of int
        Hidden layer widths.
    max_epochs : int

    Returns
    -------
    PairClassifier
    """
    from sklearn.neural_network import MLPClassifier

    from graphcloth.garments.shape import as_generator

    if n_per_state < 1:
        raise ArgumentValueError(f"n_per_state must be at least 1, got {n_per_state}")
    if not seeds:
        raise ArgumentValueError("seeds must name at least one network's seed")
    networks = []
    for seed in seeds:
        rng = as_generator(seed)
        views, labels = pair_views(n_per_state=n_per_state, rng=rng)
        model = MLPClassifier(
            hidden_layer_sizes=hidden,
            max_iter=max_epochs,
            early_stopping=True,
            n_iter_no_change=6,
            random_state=int(rng.integers(2**31)),
        )
        model.fit(views.reshape(len(views), -1), labels)
        networks.append(
            PairNetwork(
                tuple(w.astype(np.float32) for w in model.coefs_),
                tuple(b.astype(np.float32) for b in model.intercepts_),
            )
        )
    return PairClassifier(PAIR, tuple(networks))
