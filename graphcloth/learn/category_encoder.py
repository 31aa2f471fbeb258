"""Garment category from the library's learned representation: the binary-image SimCLR encoder.

The README's representation table puts the binary-image SimCLR encoder first of the learned
representations (MVGRL on skeleton or contour graphs trails it), so this is the one the
category is read from. The encoder (:class:`graphcloth.learn.resnet.SmallResNet`) is trained
with SimCLR's NT-Xent loss on upright canonical views of synthetic garments
(:func:`graphcloth.orientation.canonical_view`, 32 x 32, half mirrored), without labels; a
multinomial logistic regression on its frozen features then gives the category. Both are
written to one safetensors file (:meth:`EncoderClassifier.save`), and
``graphcloth train category --representation simclr`` retrains it.

The view is taken at the up direction :func:`graphcloth.orientation.estimate_frame` found
(the mask classifier still finds up: the encoder is trained on upright views only).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from graphcloth.learn.resnet import SmallResNet
from graphcloth.learn.simclr_training import SimCLRConfig, train_simclr
from graphcloth.randomness import as_generator
from robots.checks import ArgumentValueError, check_integer

__all__ = [
    "ENCODER_WEIGHTS",
    "EncoderClassifier",
    "load_encoder_classifier",
    "train_encoder_classifier",
]

#: Where the shipped encoder classifier lives.
ENCODER_WEIGHTS = Path(__file__).resolve().parent.parent / "data" / "category_simclr.safetensors"
#: Encoder widths: small, so that the file stays small (about 0.2 MB) and inference fast.
WIDTHS = (16, 32, 64)


@dataclass(eq=False)
class EncoderClassifier:
    """A SimCLR encoder and a linear classifier on its features.

    Attributes
    ----------
    categories : tuple of str
    encoder : SmallResNet
        Binary image (B, 1, 32, 32) -> features (B, widths[-1]), in eval mode.
    weight : (n_features, n_categories) float32
    bias : (n_categories,) float32
    mean, scale : (n_features,) float32
        Feature standardisation learnt with the classifier.
    """

    categories: tuple[str, ...]
    encoder: SmallResNet
    weight: np.ndarray
    bias: np.ndarray
    mean: np.ndarray
    scale: np.ndarray

    def features(self, views: np.ndarray) -> np.ndarray:
        """Standardised encoder features (N, n_features) of views (N, 32, 32) in [0, 1]."""
        inputs = torch.from_numpy(np.ascontiguousarray(views, np.float32))[:, None]
        return (_embed(self.encoder, inputs) - self.mean) / self.scale

    def probabilities(self, views: np.ndarray) -> np.ndarray:
        """Category probabilities (N, n_categories) of upright views (N, 32, 32)."""
        logits = self.features(views) @ self.weight + self.bias
        logits -= logits.max(axis=1, keepdims=True)
        p = np.exp(logits)
        return p / p.sum(axis=1, keepdims=True)

    def save(self, path: str | Path) -> None:
        """Write the encoder and the classifier to one safetensors file."""
        from safetensors.numpy import save_file

        tensors = {f"encoder.{k}": v.numpy() for k, v in self.encoder.state_dict().items()}
        tensors |= {"weight": self.weight, "bias": self.bias, "mean": self.mean}
        tensors["scale"] = self.scale
        metadata = {
            "categories": ",".join(self.categories),
            "widths": ",".join(map(str, WIDTHS)),
            "representation": "simclr-binary",
        }
        save_file(tensors, str(path), metadata=metadata)


@torch.no_grad()
def _embed(encoder: SmallResNet, inputs: torch.Tensor, batch_size: int = 512) -> np.ndarray:
    """Encoder features (N, n_features) of inputs (N, 1, H, W), in eval mode."""
    encoder.eval()
    chunks = [
        encoder(inputs[first : first + batch_size]).numpy()
        for first in range(0, len(inputs), batch_size)
    ]
    return np.concatenate(chunks)


def load_encoder_classifier(path: str | Path | None = None) -> EncoderClassifier:
    """Read a file written by :meth:`EncoderClassifier.save` (``None``: the shipped one).

    Raises
    ------
    FileNotFoundError
        No file at ``path``.
    robots.checks.ArgumentValueError
        The file is not an encoder classifier.
    """
    from safetensors import safe_open

    path = Path(path) if path is not None else ENCODER_WEIGHTS
    if not path.is_file():
        raise FileNotFoundError(f"no encoder classifier at {path}")
    with safe_open(str(path), framework="numpy") as handle:
        metadata = handle.metadata() or {}
        if metadata.get("representation") != "simclr-binary":
            raise ArgumentValueError(f"{path} is not a SimCLR category classifier file")
        tensors = {key: handle.get_tensor(key) for key in handle.keys()}
    widths = tuple(int(w) for w in metadata["widths"].split(","))
    encoder = SmallResNet(1, widths)
    state = {k[len("encoder.") :]: torch.from_numpy(v) for k, v in tensors.items() if "." in k}
    encoder.load_state_dict(state)
    encoder.eval()
    return EncoderClassifier(
        tuple(metadata["categories"].split(",")),
        encoder,
        tensors["weight"],
        tensors["bias"],
        tensors["mean"],
        tensors["scale"],
    )


def upright_views(
    categories: tuple[str, ...],
    *,
    n_per_category: int,
    rng: int | np.random.Generator,
    states: tuple[str, ...],
) -> tuple[np.ndarray, np.ndarray]:
    """Upright canonical views (within the mask classifier's jitter of the true up), each
    also mirrored, and their category indices: (2 n_per_category len(categories), 32, 32)."""
    from graphcloth.category import training_views

    views, labels = training_views(
        categories, n_per_category=n_per_category, rng=rng, states=states
    )
    # training_views labels category * 5 + turn; turn 0 is upright.
    upright = labels % 5 == 0
    return views[upright], labels[upright] // 5


def train_encoder_classifier(
    *,
    rng: int | np.random.Generator,
    n_per_category: int = 200,
    epochs: int = 20,
    states: tuple[str, ...] | None = None,
    progress: bool = False,
) -> EncoderClassifier:
    """Train the SimCLR encoder on unlabelled upright views, then the linear classifier.

    Parameters
    ----------
    rng : int or numpy.random.Generator
        Seeds the garments, the encoder's training and the classifier.
    n_per_category : int
        Garments per category (two views each: as it lies and mirrored).
    epochs : int
        SimCLR epochs.
    states : tuple of str, optional
        :data:`graphcloth.garments.states.STATES` the garments lie in; ``None``: all.
    progress : bool
        Show the training's progress bar.

    Returns
    -------
    EncoderClassifier
    """
    from sklearn.linear_model import LogisticRegression

    from graphcloth.garments.states import LYING_CATEGORIES, STATES

    check_integer(n_per_category, "n_per_category", minimum=2, maximum=100_000)
    check_integer(epochs, "epochs", minimum=1, maximum=100_000)
    rng = as_generator(rng)
    views, labels = upright_views(
        LYING_CATEGORIES,
        n_per_category=n_per_category,
        rng=rng,
        states=STATES if states is None else states,
    )
    inputs = torch.from_numpy(views)[:, None]
    config = SimCLRConfig(image_size=views.shape[-1], widths=WIDTHS, projection=32, epochs=epochs)
    trained = train_simclr(inputs, config, rng=int(rng.integers(2**31)), progress=progress)
    encoder = trained.model.encoder.eval()
    features = _embed(encoder, inputs)
    mean = features.mean(axis=0)
    scale = features.std(axis=0) + 1e-6
    model = LogisticRegression(max_iter=2000, C=1.0)
    model.fit((features - mean) / scale, labels)
    if len(model.classes_) != len(LYING_CATEGORIES):
        raise ArgumentValueError("training views did not cover every category")
    return EncoderClassifier(
        LYING_CATEGORIES,
        encoder,
        model.coef_.T.astype(np.float32),
        model.intercept_.astype(np.float32),
        mean.astype(np.float32),
        scale.astype(np.float32),
    )
