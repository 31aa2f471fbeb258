"""The plan JSON form is a public contract."""

import json

import pytest

from graphcloth.garments import sample_garment
from graphcloth.planning import flatten_plan_from_images, fold_plan_from_image
from planners.task import Plan, PlanError


def test_fold_plan_json_contract_and_round_trip(tmp_path):
    plan = fold_plan_from_image(sample_garment("trousers", rng=2).mask, category="trousers").plan
    document = plan.to_json()
    assert set(document) == {"kind", "category", "image_size", "steps"}
    assert document["kind"] == "fold" and document["category"] == "trousers"
    assert document["image_size"] == [160, 160]
    for step in document["steps"]:
        assert set(step) == {"pick", "place"}
        for end in step.values():
            assert set(end) == {"node", "xy"} and isinstance(end["node"], int)
            assert len(end["xy"]) == 2
    plan.save(tmp_path / "plan.json")
    assert json.loads((tmp_path / "plan.json").read_text()) == document
    assert Plan.load(tmp_path / "plan.json") == plan


def test_flatten_plan_round_trip():
    a = sample_garment("vest", rng=1, deform=False).mask
    b = sample_garment("vest", rng=1).mask
    plan = flatten_plan_from_images(b, a, n_nodes=32).plan
    assert plan.kind == "flatten"
    assert Plan.from_json(json.loads(json.dumps(plan.to_json()))) == plan


def test_malformed_documents(tmp_path):
    with pytest.raises(PlanError, match="plan document lacks the field 'image_size'"):
        Plan.from_json({"kind": "fold"})
    with pytest.raises(PlanError, match=r"plan document.kind must be one of \['fold', 'flatten'\]"):
        Plan.from_json({"kind": "iron", "category": None, "image_size": [1, 1], "steps": []})
    (tmp_path / "bad.json").write_text("[")
    with pytest.raises(PlanError, match="cannot read"):
        Plan.load(tmp_path / "bad.json")
