"""The pair classifier's second look at long sleeve tops against long sleeve outwear."""

import numpy as np
import pytest

from graphcloth.category import DEFAULT_WEIGHTS
from graphcloth.category_pair import (
    PAIR,
    PairClassifier,
    PairNetwork,
    load_pair_classifier,
    train_pair_classifier,
)
from graphcloth.garments.states import sample_lying_garment
from graphcloth.orientation import estimate_frame
from robots.checks import ArgumentValueError

# Seeds away from the tuning seeds (200000...) and the held-out ones (100000...).
SEEDS = range(300_000, 300_020)


def _silent(pair: PairClassifier) -> PairClassifier:
    """``pair`` with its output layers zeroed: log-odds 0, the mask classifier decides."""
    networks = tuple(
        PairNetwork(
            (*n.weights[:-1], np.zeros_like(n.weights[-1])),
            (*n.biases[:-1], np.zeros_like(n.biases[-1])),
        )
        for n in pair.networks
    )
    return PairClassifier(pair.categories, networks)


def test_collared_tops_and_hooded_outwear_are_told_apart_better_with_the_pair(monkeypatch):
    from graphcloth import orientation

    # The pair alone: the full mask's cues (a hem notch, a collar's width) left out.
    monkeypatch.setattr(orientation, "_outwear_cue_odds", lambda mask, up: 0.0)
    pair = load_pair_classifier()
    right = {"with": 0, "without": 0}
    for category, state in ((PAIR[0], "collar"), (PAIR[1], "hood")):
        for seed in SEEDS:
            mask = sample_lying_garment(category, rng=seed, state=state).garment.mask
            for name, model in (("with", pair), ("without", _silent(pair))):
                frame = estimate_frame(mask, pair_classifier=model)
                right[name] += frame.category.category == category
    assert right["with"] > right["without"], right


def test_the_pair_shares_the_two_categories_probability():
    lying = sample_lying_garment(PAIR[1], rng=300_001, state="hood")
    with_pair = estimate_frame(lying.garment.mask).category.probabilities
    without = estimate_frame(
        lying.garment.mask, pair_classifier=_silent(load_pair_classifier())
    ).category.probabilities
    assert sum(with_pair.values()) == pytest.approx(1.0)
    pair_total = with_pair[PAIR[0]] + with_pair[PAIR[1]]
    assert pair_total == pytest.approx(without[PAIR[0]] + without[PAIR[1]])
    others = [c for c in with_pair if c not in PAIR]
    np.testing.assert_allclose([with_pair[c] for c in others], [without[c] for c in others])


@pytest.mark.filterwarnings("ignore:Stochastic Optimizer")  # two epochs: not converged
def test_a_pair_classifier_trains_saves_and_loads(tmp_path):
    pair = train_pair_classifier(seeds=(1, 2), n_per_state=2, hidden=(8,), max_epochs=2)
    path = tmp_path / "pair.safetensors"
    pair.save(path)
    loaded = load_pair_classifier(path)
    assert loaded.categories == PAIR and len(loaded.networks) == 2
    views = np.random.default_rng(0).random((3, 32, 32)).astype(np.float32)
    np.testing.assert_allclose(loaded.log_odds(views), pair.log_odds(views), rtol=1e-6)
    mean = np.mean([network.log_odds(views) for network in pair.networks], axis=0)
    np.testing.assert_allclose(pair.log_odds(views), mean)
    with pytest.raises(ArgumentValueError, match="n_per_state"):
        train_pair_classifier(seeds=(1,), n_per_state=0)
    with pytest.raises(ArgumentValueError, match="seeds"):
        train_pair_classifier(seeds=())


def test_files_that_are_not_pair_classifiers_are_refused(tmp_path):
    with pytest.raises(ArgumentValueError, match="not a pair classifier"):
        load_pair_classifier(DEFAULT_WEIGHTS)
    with pytest.raises(FileNotFoundError):
        load_pair_classifier(tmp_path / "none.safetensors")


@pytest.mark.filterwarnings("ignore:Stochastic Optimizer")
def test_the_train_command_writes_a_pair_classifier(tmp_path, capsys):
    from graphcloth.cli import main

    out = tmp_path / "pair.safetensors"
    args = ["train", "category", "--representation", "pair", "--per-category", "1"]
    assert main([*args, "--out", str(out)]) == 0
    assert str(out) in capsys.readouterr().out
    assert load_pair_classifier(out).categories == PAIR
