"""Garment category (and upright-ness) from a canonical view of the mask.

A small multilayer perceptron on the 32 x 32 canonical view of a binary mask (see
:func:`graphcloth.orientation.canonical_view`) gives, for each category, the probability that
the view shows that category upright, turned by one, two or three quarter turns, or turned
between quarter turns. It is trained on synthetic garments
(:func:`graphcloth.garments.states.sample_lying_garment`) at random rotations, half of them
mirrored, in every state (flat, a corner or a sleeve folded under, draped, ragged outline),
and shipped as ``graphcloth/data/category_mlp.safetensors`` (no download). Inference is NumPy
only; training uses scikit-learn. The category can also be read from the library's learned
representation, the binary-image SimCLR encoder (:mod:`graphcloth.learn.category_encoder`);
measured side by side on held-out garments this MLP is the better, so it is the default.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from robots.checks import ArgumentValueError

__all__ = [
    "DEFAULT_WEIGHTS",
    "CategoryEstimate",
    "MaskClassifier",
    "load_classifier",
    "train_classifier",
]

#: The shipped classifier.
DEFAULT_WEIGHTS = Path(__file__).parent / "data" / "category_mlp.safetensors"
# Outputs per category: upright, turned by one, two or three quarter turns, and "between
# quarter turns" (15-75 degrees off any), which teaches the classifier that a view a little
# off upright is not upright.
_TURNS = 5
_BETWEEN = 4


@dataclass(frozen=True)
class CategoryEstimate:
    """A garment category found from a mask.

    Attributes
    ----------
    category : str
        The most likely category.
    confidence : float in [0, 1]
        Its probability.
    probabilities : dict of str -> float
        Every category's probability (they sum to 1).
    doubtful : bool
        ``confidence`` is below the threshold the estimate was made with: a plan should say
        so rather than trust the category.
    classifier : str
        Which classifier gave it: ``"mask-mlp"`` (this module's) or ``"simclr-binary"``
        (:mod:`graphcloth.learn.category_encoder`).
    """

    category: str
    confidence: float
    probabilities: dict[str, float]
    doubtful: bool
    classifier: str = "mask-mlp"


@dataclass(frozen=True, eq=False)
class MaskClassifier:
    """A multilayer perceptron (ReLU hidden layers, softmax output) over canonical views.

    Attributes
    ----------
    categories : tuple of str
    weights : tuple of (n_in, n_out) float32 arrays
    biases : tuple of (n_out,) float32 arrays
        The last layer has ``len(categories) * 5`` outputs: category-major, then upright, one,
        two, three quarter turns and between quarter turns.
    """

    categories: tuple[str, ...]
    weights: tuple[np.ndarray, ...]
    biases: tuple[np.ndarray, ...]

    def probabilities(self, views: np.ndarray) -> np.ndarray:
        """Probabilities ``(N, n_categories, 5)`` of views ``(N, 32, 32)``, 1 in all per view:
        upright, turned by 1-3 quarter turns, between quarter turns."""
        x = np.asarray(views, np.float32).reshape(len(views), -1)
        for i, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            x = x @ w + b
            if i < len(self.weights) - 1:
                x = np.maximum(x, 0.0)
        x = x - x.max(axis=1, keepdims=True)
        p = np.exp(x)
        p /= p.sum(axis=1, keepdims=True)
        return p.reshape(len(views), len(self.categories), _TURNS)

    def save(self, path: str | Path) -> None:
        """Write the classifier as a safetensors file (categories in its metadata)."""
        from safetensors.numpy import save_file

        tensors = {f"weight_{i}": w for i, w in enumerate(self.weights)}
        tensors |= {f"bias_{i}": b for i, b in enumerate(self.biases)}
        save_file(tensors, str(path), metadata={"categories": ",".join(self.categories)})


def load_classifier(path: str | Path | None = None) -> MaskClassifier:
    """Read a classifier written by :meth:`MaskClassifier.save` (``None``: the shipped one).

    A file is read once per modification time: every plan made without a classifier asks for
    the shipped one, and reading it costs about 4 ms, a fifth of a whole image-to-plan call.
    The arrays returned are read-only, since callers share them.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    robots.checks.ArgumentValueError
        If it is not a classifier file.
    """
    path = Path(path) if path is not None else DEFAULT_WEIGHTS
    if not path.is_file():
        raise FileNotFoundError(f"no classifier weights at {path}")
    return _read_classifier(str(path.resolve()), path.stat().st_mtime_ns)


@lru_cache(maxsize=8)
def _read_classifier(path: str, mtime_ns: int) -> MaskClassifier:
    """The classifier in ``path`` as it was at ``mtime_ns`` (the cache key)."""
    from safetensors import safe_open

    with safe_open(path, framework="numpy") as handle:
        metadata = handle.metadata() or {}
        if "categories" not in metadata:
            raise ArgumentValueError(f"{path} is not a category classifier file (no categories)")
        n_layers = sum(1 for key in handle.keys() if key.startswith("weight_"))
        weights = tuple(handle.get_tensor(f"weight_{i}") for i in range(n_layers))
        biases = tuple(handle.get_tensor(f"bias_{i}") for i in range(n_layers))
    # Weights this small are denormal floats, which slow matrix products many times over
    # and change no probability: flush them to zero.
    weights = tuple(np.where(np.abs(w) < 1e-30, np.float32(0.0), w) for w in weights)
    for array in (*weights, *biases):
        array.flags.writeable = False
    categories = tuple(metadata["categories"].split(","))
    if weights[-1].shape[1] != len(categories) * _TURNS:
        raise ArgumentValueError(
            f"{path}: last layer has {weights[-1].shape[1]} outputs, expected"
            f" {len(categories) * _TURNS}"
        )
    return MaskClassifier(categories, weights, biases)


def training_views(
    categories: tuple[str, ...],
    *,
    n_per_category: int,
    rng: int | np.random.Generator,
    states: tuple[str, ...] = ("flat",),
    jitter_deg: float = 6.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Canonical views of sampled garments at their true up (turned by 0-3 quarter turns and
    by up to ``jitter_deg`` degrees, as an estimated symmetry axis is), and their labels.

    Each garment lies in one of ``states`` (:data:`graphcloth.garments.states.STATES`),
    drawn uniformly among those its category can lie in.

    Returns
    -------
    views : (n_per_category * len(categories) * 10, 32, 32) float32
    labels : (same,) int64, ``category_index * 5 + turn``: turn 0-3 quarter turns, 4 between
        quarter turns (15-75 degrees off any).
    """
    from graphcloth.garments.shape import as_generator
    from graphcloth.garments.states import sample_lying_garment, state_applies
    from graphcloth.orientation import canonical_view

    rng = as_generator(rng)
    views, labels = [], []
    for index, category in enumerate(categories):
        usable = [s for s in states if state_applies(category, s)]
        for _ in range(n_per_category):
            state = usable[int(rng.integers(len(usable)))]
            lying = sample_lying_garment(category, rng=rng, state=state)
            base = np.rad2deg(np.arctan2(lying.up[0], -lying.up[1]))
            for turn in range(_TURNS):
                # A view whose up is the true up turned back by `turn` quarter turns shows the
                # garment turned by `turn` quarter turns.
                if turn == _BETWEEN:
                    off = rng.uniform(15.0, 75.0) + 90.0 * int(rng.integers(4))
                    angle = base - off
                else:
                    angle = base - 90.0 * turn + rng.uniform(-jitter_deg, jitter_deg)
                theta = np.deg2rad(angle)
                view = canonical_view(lying.garment.mask, (np.sin(theta), -np.cos(theta)))
                for mirror in (False, True):
                    views.append(view[:, ::-1] if mirror else view)
                    labels.append(index * _TURNS + turn)
    return np.stack(views).astype(np.float32), np.array(labels, np.int64)


def train_classifier(
    *,
    rng: int | np.random.Generator,
    n_per_category: int = 700,
    states: tuple[str, ...] | None = None,
    hidden: tuple[int, ...] = (256, 128),
    max_epochs: int = 60,
) -> MaskClassifier:
    """Train the category classifier on synthetic garments (scikit-learn's MLP, Adam).

    Parameters
    ----------
    rng : int or numpy.random.Generator
        Seeds the garments and the network's initialisation and batches.
    n_per_category : int
        Garments sampled per category (each gives 10 views).
    states : tuple of str, optional
        States the garments lie in (see :func:`training_views`); ``None``: all of them.
    hidden : tuple of int
        Hidden layer widths.
    max_epochs : int

    Returns
    -------
    MaskClassifier
    """
    from sklearn.neural_network import MLPClassifier

    from graphcloth.garments.shape import as_generator
    from graphcloth.garments.states import LYING_CATEGORIES, STATES

    if n_per_category < 1:
        raise ArgumentValueError(f"n_per_category must be at least 1, got {n_per_category}")
    rng = as_generator(rng)
    views, labels = training_views(
        LYING_CATEGORIES,
        n_per_category=n_per_category,
        rng=rng,
        states=STATES if states is None else states,
    )
    model = MLPClassifier(
        hidden_layer_sizes=hidden,
        max_iter=max_epochs,
        early_stopping=True,
        n_iter_no_change=6,
        random_state=int(rng.integers(2**31)),
    )
    model.fit(views.reshape(len(views), -1), labels)
    if len(model.classes_) != len(LYING_CATEGORIES) * _TURNS:
        raise ArgumentValueError("training data did not cover every category and quarter turn")
    return MaskClassifier(
        LYING_CATEGORIES,
        tuple(w.astype(np.float32) for w in model.coefs_),
        tuple(b.astype(np.float32) for b in model.intercepts_),
    )
