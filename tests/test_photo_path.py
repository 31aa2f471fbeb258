"""The photograph path (image -> mask -> frame -> plan) with a classifier loaded once."""

import json

from graphcloth.category import MaskClassifier, load_classifier
from graphcloth.garments import sample_garment
from graphcloth.planning import fold_plan_from_image


def test_a_classifier_passed_in_plans_as_the_shipped_one_read_per_call():
    image = sample_garment("short-sleeve-top", rng=4, image_size=(320, 240)).image
    shipped = load_classifier()
    each_call = fold_plan_from_image(image, accept_doubtful_mask=True)
    passed = fold_plan_from_image(image, accept_doubtful_mask=True, classifier=shipped)
    assert json.dumps(passed.to_json()) == json.dumps(each_call.to_json())
    assert passed.category == "short-sleeve-top"
    # The classifier passed is the one used: renamed categories name the category found.
    renamed = MaskClassifier(
        tuple(f"renamed-{c}" for c in shipped.categories), shipped.weights, shipped.biases
    )
    frame = fold_plan_from_image(
        image, accept_doubtful_mask=True, classifier=renamed, category="short-sleeve-top"
    ).frame
    assert frame.category.category == "renamed-short-sleeve-top"
