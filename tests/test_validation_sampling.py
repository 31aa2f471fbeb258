"""Every sampling function reads ``rng`` through ``robots.checks.as_generator`` (or
``as_seed``): a seed or a Generator, never ``None``, a float, a bool or a negative number; the
cloth disturbances refuse odd seeds and odd numbers before the cloth moves."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import mujoco
import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from test_validation_support import ODD_NUMBERS, PROPERTY, refused_naming, within

from robots.cloth import Cloth, add_garment, crumple, drag, settle
from robots.scene import workcell_spec

# ================================ ALLOWLIST (to be emptied) ================================
#: Files still allowed ``numpy.random.default_rng(<a name>)``: another helper's, converted on
#: its own branch. The lead empties it after merging; an entry with no such call left fails.
DEFAULT_RNG_ALLOWED: frozenset[str] = frozenset({"graphcloth/datasets/pile_scenes.py"})
# ===========================================================================================

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("graphcloth", "planners", "robots")


def raw_generators(source: str) -> list[int]:
    """Lines of ``source`` that make a Generator straight from a caller's value
    (``np.random.default_rng(rng)``), bypassing the seed checks; derived seeds
    (``default_rng(as_seed(rng))``, ``default_rng([seed, index])``) are fine."""
    lines = []
    for node in ast.walk(ast.parse(source)):
        if not (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)):
            continue
        if node.func.attr != "default_rng" or not node.args:
            continue
        argument = node.args[0]
        if isinstance(argument, ast.Name | ast.Attribute | ast.Subscript):
            lines.append(node.lineno)
    return sorted(lines)


def test_the_finder_sees_a_raw_generator():
    source = (
        "import numpy as np\n"
        "def f(rng, config, seed):\n"
        "    a = np.random.default_rng(rng)\n"
        "    b = np.random.default_rng(config.seed)\n"
        "    c = np.random.default_rng(as_seed(seed))\n"
        "    d = np.random.default_rng([seed, 1])\n"
    )
    assert raw_generators(source) == [3, 4]


def test_no_generator_is_made_from_an_unchecked_seed():
    offenders = []
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            name = path.relative_to(ROOT).as_posix()
            if name == "robots/checks.py" or name in DEFAULT_RNG_ALLOWED:
                continue
            offenders += [f"{name}:{line}" for line in raw_generators(path.read_text())]
    assert not offenders, "use robots.checks.as_generator(rng):\n  " + "\n  ".join(offenders)


@pytest.mark.parametrize("name", sorted(DEFAULT_RNG_ALLOWED))
def test_the_allowlist_holds_only_files_that_still_need_it(name):
    assert raw_generators((ROOT / name).read_text()), f"remove {name} from DEFAULT_RNG_ALLOWED"


# --- the cloth disturbances ----------------------------------------------------------------

SQUARE = np.array([[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]])


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    spec = workcell_spec(cache=tmp_path_factory.mktemp("mesh_cache"))
    garment = add_garment(spec, SQUARE, position=(1.0, 0.2), grasp_bodies={})
    model = spec.compile()
    data = mujoco.MjData(model)
    return model, data, Cloth(model, data, garment)


@pytest.mark.parametrize("rng", [None, 1.5, 2.0, -1, True, "3"])
@pytest.mark.parametrize("disturb", [drag, crumple])
def test_disturbances_refuse_odd_seeds_before_moving_the_cloth(scene, disturb, rng):
    model, data, cloth = scene
    before = cloth.vertices().copy()
    with pytest.raises((TypeError, ValueError), match="rng"):
        disturb((model, data), cloth, rng)
    np.testing.assert_array_equal(cloth.vertices(), before)


#: (function, parameter, low, high): the documented range of each number a disturbance takes.
RANGES = [
    (drag, "lift", 0.0, 1.0),
    (drag, "speed", 0.05, 5.0),
    (drag, "margin", 0.0, math.inf),
    (drag, "settle_s", 0.0, 60.0),
    (crumple, "speed", 0.05, 5.0),
    (crumple, "drops", 1, 100),
    (crumple, "settle_s", 0.0, 60.0),
    (settle, "seconds", 0.0, 60.0),
]


@given(case=st.sampled_from(RANGES), value=ODD_NUMBERS)
@PROPERTY
def test_disturbance_numbers_out_of_range_are_refused_before_the_cloth_moves(scene, case, value):
    disturb, name, low, high = case
    integer = isinstance(low, int)
    valid = low <= value <= high and (not integer or isinstance(value, int))
    assume(not valid)  # a valid value would run the disturbance, not this test's subject
    model, data, cloth = scene
    before = cloth.vertices().copy()
    if disturb is settle:
        _, error = within(settle, (model, data), value)
    else:
        _, error = within(disturb, (model, data), cloth, 0, **{name: value})
    refused_naming(error, "settle time" if disturb is settle else name)
    np.testing.assert_array_equal(cloth.vertices(), before)
