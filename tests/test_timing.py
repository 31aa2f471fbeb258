"""planners.timing.timed: the wall time of a block, also when the block raises."""

import time

import pytest

from planners.timing import timed


def test_timed_measures_the_block_and_then_keeps_its_duration():
    with timed() as clock:
        time.sleep(0.01)
        during = clock.seconds
    assert during >= 0.01  # time.sleep sleeps at least this long
    done = clock.seconds
    assert done >= during
    time.sleep(0.005)
    assert clock.seconds == done  # frozen once the block ended
    assert "done" in repr(clock)


def test_timed_records_a_block_that_raised():
    with pytest.raises(KeyError), timed() as clock:
        time.sleep(0.005)
        raise KeyError("stage failed")
    assert clock.seconds >= 0.005


def test_an_unstarted_timer_says_how_to_use_it():
    with pytest.raises(RuntimeError, match="with timed"):
        _ = timed().seconds
