"""The flattening table from hand-made trial records: episodes that took no step count."""

from __future__ import annotations

from graphcloth.pipeline.experiments import flatten_table
from graphcloth.trials import TrialRecord, TrialRun


def _record(seed: int, scores: list[float], unstable: str | None = None) -> TrialRecord:
    outcome = {
        "unstable": unstable,
        "scores": scores,
        "score": scores[-1] if scores and unstable is None else None,
        "final_coverage": 0.5,
        "wall_time_s": 10.0,
    }
    config = {"category": "trousers", "episode": {"max_steps": 2}}
    return TrialRecord(f"trousers-{seed}", seed, config, outcome, None, 10.0, "", "host:1")


def test_an_episode_that_took_no_step_scores_zero_and_an_unstable_one_is_left_out() -> None:
    records = [
        _record(0, [0.4, 0.6]),
        _record(1, []),  # left alone or every step refused: ends as it began
        _record(2, [0.9], unstable="NaN in qpos"),
    ]
    (row,) = flatten_table(TrialRun(records, ran=3, wall_time_s=30.0), ("trousers",))
    assert row["unstable"] == 1
    assert row["score_mean"] == 0.3  # (0.6 + 0.0) / 2
    assert row["score_max"] == 0.6
    assert row["first_step_score"] == 0.4  # only the episode that took a step has a first step
