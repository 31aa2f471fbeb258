"""Every method's mFDR at a matched coverage, from its curve."""

import numpy as np

from graphcloth.segment.matched import felzenszwalb_curve, mfdr_at_coverage
from graphcloth.segment.synthetic import synthetic_split


def test_the_mfdr_at_a_coverage_is_the_best_point_that_claims_that_much():
    curve = [[0.0, 0.04, 0.7, 0.0], [0.3, 0.01, 0.55, 0.0], [0.6, 0.002, 0.2, 0.0]]
    assert mfdr_at_coverage(curve, 0.5) == 0.01
    assert mfdr_at_coverage(curve, 0.6) == 0.04
    assert mfdr_at_coverage(curve, 0.1) == 0.002
    assert mfdr_at_coverage(curve, 0.8) is None


def test_the_felzenszwalb_curve_holds_the_table_row_at_the_study_scale():
    from graphcloth.segment.experiment import evaluate
    from graphcloth.segment.methods import FelzenszwalbSegmenter

    _, val = synthetic_split(1, 2, rng=5)
    curve = felzenszwalb_curve(val, (100.0, 500.0))
    assert [point[0] for point in curve] == [100.0, 500.0]
    row, _ = evaluate(FelzenszwalbSegmenter(), val)
    assert curve[1][1:3] == [row.mfdr, row.coverage]
    assert curve[0][1:3] != curve[1][1:3]  # the scale changes the areas
    assert np.isfinite(np.array(curve)).all()
