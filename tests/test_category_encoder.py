"""The category classifier on the binary-image SimCLR encoder (learn.category_encoder)."""

import numpy as np
import pytest
import torch

from graphcloth.frame_evaluation import evaluate_categories
from graphcloth.garments.states import LYING_CATEGORIES, sample_lying_garment
from graphcloth.learn.category_encoder import (
    ENCODER_WEIGHTS,
    load_encoder_classifier,
    train_encoder_classifier,
    upright_views,
)
from graphcloth.orientation import estimate_frame
from graphcloth.planning import fold_plan_from_image


def test_the_shipped_encoder_classifier_is_small_and_finds_categories():
    assert ENCODER_WEIGHTS.stat().st_size < 1_000_000
    model = load_encoder_classifier()
    assert model.categories == LYING_CATEGORIES
    # Garments the classifier never saw (its training stream is seed 0's), upright views.
    views, labels = upright_views(
        ("towel", "trousers", "long-sleeve-top"), n_per_category=4, rng=777, states=("flat",)
    )
    p = model.probabilities(views)
    np.testing.assert_allclose(p.sum(axis=1), 1.0, rtol=1e-5)
    found = np.array([model.categories.index(c) for c in ("towel", "trousers", "long-sleeve-top")])
    assert np.mean(np.argmax(p, axis=1) == found[labels]) >= 0.9


def test_the_frame_can_take_its_category_from_the_encoder():
    model = load_encoder_classifier()
    lying = sample_lying_garment("shorts", rng=424_242)
    by_mask = estimate_frame(lying.garment.mask)
    by_encoder = estimate_frame(lying.garment.mask, category_model=model)
    # Up is the mask classifier's either way; the category's probabilities are the encoder's.
    assert by_encoder.orientation == by_mask.orientation
    assert by_encoder.category.category == "shorts"
    assert by_encoder.category.probabilities != by_mask.category.probabilities
    np.testing.assert_allclose(sum(by_encoder.category.probabilities.values()), 1.0, rtol=1e-5)
    result = fold_plan_from_image(lying.garment.mask, category_model=model)
    assert result.category == "shorts" and len(result.plan) == 2
    # A threshold above every probability makes the estimate say it is doubtful.
    doubtful = estimate_frame(lying.garment.mask, category_model=model, min_confidence=1.01)
    assert doubtful.category.doubtful


def test_training_is_seeded_and_round_trips_through_safetensors(tmp_path):
    torch.set_num_threads(1)
    options = dict(n_per_category=2, epochs=1, states=("flat",))
    first = train_encoder_classifier(rng=3, **options)
    again = train_encoder_classifier(rng=3, **options)
    np.testing.assert_array_equal(first.weight, again.weight)
    first.save(tmp_path / "e.safetensors")
    loaded = load_encoder_classifier(tmp_path / "e.safetensors")
    views = np.random.default_rng(0).random((3, 32, 32), dtype=np.float32)
    np.testing.assert_allclose(loaded.probabilities(views), first.probabilities(views), rtol=1e-5)


def test_bad_files_and_options(tmp_path):
    from safetensors.numpy import save_file

    with pytest.raises(FileNotFoundError, match="no encoder classifier"):
        load_encoder_classifier(tmp_path / "missing.safetensors")
    save_file({"weight": np.zeros((2, 2), np.float32)}, str(tmp_path / "other.safetensors"))
    with pytest.raises(ValueError, match="not a SimCLR category classifier"):
        load_encoder_classifier(tmp_path / "other.safetensors")
    with pytest.raises(ValueError, match="n_per_category"):
        train_encoder_classifier(rng=0, n_per_category=1)


def test_both_classifiers_are_measured_side_by_side():
    (row,) = evaluate_categories(("towel",), states=("flat",), seeds=range(424_000, 424_003))
    assert (row.category, row.state, row.n) == ("towel", "flat", 3)
    assert 0.0 <= row.encoder_doubtful <= 1.0
    assert row.mask_top1 == 1.0 and row.encoder_top1 >= 2 / 3


def test_the_command_line_plans_with_the_encoders_category(tmp_path):
    import json

    from graphcloth.cli import main
    from graphcloth.io import write_image

    image = sample_lying_garment("trousers", rng=123_456).garment.image
    write_image(image, tmp_path / "trousers.png")
    out = tmp_path / "plan.json"
    argv = ["plan", "fold", str(tmp_path / "trousers.png"), "--out", str(out)]
    assert main([*argv, "--category-from", "simclr"]) == 0
    frame = json.loads(out.read_text())["frame"]
    assert frame["category"] == "trousers" and frame["category_classifier"] == "simclr-binary"
    assert main(argv) == 0
    assert json.loads(out.read_text())["frame"]["category_classifier"] == "mask-mlp"
