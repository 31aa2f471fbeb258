"""The stage split of ``benchmarks/bench_sim.py``: MuJoCo's own timers, read as CPU seconds."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import mujoco
import pytest

BENCH = Path(__file__).resolve().parent.parent / "benchmarks" / "bench_sim.py"

# a box dropped on a plane: contacts, so the constraint solver and collision detection run
BOX_ON_PLANE = """
<mujoco>
  <worldbody>
    <geom type="plane" size="1 1 0.1"/>
    <body pos="0 0 0.2"><freejoint/><geom type="box" size="0.05 0.05 0.05"/></body>
  </worldbody>
</mujoco>
"""


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("bench_sim", BENCH)
    module = importlib.util.module_from_spec(spec)
    sys.modules["bench_sim"] = module  # its dataclasses look their module up
    try:
        spec.loader.exec_module(module)
        yield module
    finally:
        del sys.modules["bench_sim"]


def test_stage_split_adds_up_to_the_step_and_the_timer_is_restored(bench):
    model = mujoco.MjModel.from_xml_string(BOX_ON_PLANE)
    data = mujoco.MjData(model)
    assert mujoco.get_mjcb_time() is None
    with bench.stage_timing():
        before = bench.stage_seconds(data)
        mujoco.mj_step(model, data, nstep=400)  # falls 0.15 m and rests on the plane
        after = bench.stage_seconds(data)
    assert mujoco.get_mjcb_time() is None
    assert data.ncon > 0
    split = bench.stage_split(before, after)
    assert split["step"] > 0 and split["constraint"] > 0 and split["collision"] > 0
    assert split["other"] >= 0
    assert split["constraint"] + split["collision"] + split["other"] == pytest.approx(split["step"])
