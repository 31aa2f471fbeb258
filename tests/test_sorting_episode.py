"""``graphcloth sim sort``: Baxter takes items from a pile, hangs each, classifies it."""

import json

import numpy as np
import pytest

from graphcloth.cli import main
from graphcloth.sorting.episode_config import SortConfig
from graphcloth.sorting.experiment import SORTING_CATEGORIES


def test_quick_sort_episode_grasps_hangs_photographs_and_classifies(tmp_path):
    """The whole episode, 2 items x 1 grasp and a 6-view database: about 45 s of CPU (over
    the 20 s a test should take: it is the one end-to-end run of the sorting system, Baxter,
    OMPL, MuJoCo cloth and the classifier together)."""
    out = tmp_path / "sort"
    code = main(
        ["sim", "sort", "--quick", "--items", "2", "--grasps", "1", "--seed", "0",
         "--no-video", "--out", str(out)]
    )  # fmt: skip
    assert code == 0
    result = json.loads((out / "result.json").read_text())
    assert len(result["categories"]) == 2 and set(result["categories"]) <= set(SORTING_CATEGORIES)
    photographed = [item for item in result["items"] if item["views"]]
    assert photographed, result["items"]
    for item in result["items"]:
        assert item["true"] in (None, result["categories"][item["item"] or 0])
        for grasp in item["grasps"]:
            heights = grasp["bobbing_heights_m"]
            # bobbing: each retry closes lower, never below the floor above the table
            assert np.all(np.diff(heights) < 0)
            assert grasp["tries"] <= len(heights)
            if grasp["photographed"]:
                assert grasp["held_items"] and len(grasp["speeds_m_s"]) == 2
                # the item hung still for its photographs
                assert max(grasp["speeds_m_s"]) < SortConfig().timing.rest_speed
    for item in photographed:
        assert item["views"] == 2 * sum(g["photographed"] for g in item["grasps"])
        assert item["predicted"] in SORTING_CATEGORIES
        assert item["correct"] == (item["predicted"] == item["true"])
        name = f"{item['round']}_{next(g['attempt'] for g in item['grasps'] if g['photographed'])}"
        for side in ("front", "side"):
            assert (out / f"view_{name}_{side}.png").is_file()
        plan = json.loads((out / f"plan_{name}.json").read_text())
        assert {"to_pick", "to_hang", "turn", "to_release", "home"} <= set(plan["motions"])
    assert result["accuracy"] == pytest.approx(
        sum(i["correct"] for i in result["items"]) / len(result["categories"])
    )
    assert (out / "look_0_0_areas.png").is_file() and (out / "look_0_0_disparity.png").is_file()
    # an item whose last grasp was photographed was released above the basket and lies in it
    for item in result["items"]:
        if item["grasps"][-1]["photographed"]:
            assert item["item"] in result["in_basket"]
            x, y, _ = result["final_centroids_m"][item["item"]]
            assert abs(x - 0.7) < 0.15 and abs(y + 0.6) < 0.15


def test_sort_config_refuses_bad_settings():
    with pytest.raises(ValueError, match="items"):
        SortConfig(items=7)
    with pytest.raises(ValueError, match="combination"):
        SortConfig(combination="Combo Z")
    with pytest.raises(ValueError, match="scale"):
        SortConfig(scale=1.0)  # the framing is at the pile's scale
    a, b = SortConfig(items=3, seed=4), SortConfig(items=3, seed=4)
    assert a.pile_categories() == b.pile_categories()
    assert len(set(a.pile_categories())) == 3
