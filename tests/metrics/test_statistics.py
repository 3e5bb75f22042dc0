"""Seed statistics and the paired bootstrap of differences, against hand-worked cases."""

from __future__ import annotations

import numpy as np
import pytest

from pvhdet.metrics import mean_std, paired_difference


def frame_row(frame: int, tp: int, fp: int, fn: int) -> list[float]:
    """One per_frame.csv row: frame, TP, FP, FN, N_gt = TP + FN, MODP sum (unused here), N_pred."""
    return [frame, tp, fp, fn, tp + fn, 0.0, tp + fp]


def test_mean_std_is_the_sample_spread():
    assert mean_std([90.0, 92.0, 94.0]) == pytest.approx((92.0, 2.0))  # sqrt(((-2)^2 + 0 + 2^2) / 2)
    assert mean_std([91.0]) == (91.0, 0.0)


def test_paired_difference_pools_seeds_and_resamples_frames_together():
    # Two frames of 10 people each. Reference: no errors. Run, seed 0: 1 miss on frame 0; seed 1:
    # 1 false positive on frame 1. Pooled over the seeds: 2 errors over 40 people -> MODA 95 vs 100.
    reference = [np.array([frame_row(0, 10, 0, 0), frame_row(1, 10, 0, 0)])] * 2
    runs = [np.array([frame_row(0, 9, 0, 1), frame_row(1, 10, 0, 0)]), np.array([frame_row(1, 10, 1, 0), frame_row(0, 10, 0, 0)])]
    d = paired_difference(runs, reference, "moda", resamples=4000)
    assert d["difference"] == pytest.approx(-5.0)
    # Each draw of the two frames holds 0, 1 or 2 copies of frame 0 (probabilities 1/4, 1/2, 1/4);
    # every draw has 1 error per copy of each frame over 20 people a copy: always 2/40 -> -5.
    assert (d["ci_low"], d["ci_high"]) == pytest.approx((-5.0, -5.0))
    assert d["frames"] == 2


def test_paired_difference_interval_spans_the_frame_draws():
    # Frame 0: the run misses 2 of 10; frame 1: the run is perfect. The draws {0,0}, {0,1}, {1,1}
    # give MODA differences -20, -10 and 0 with probabilities 1/4, 1/2, 1/4, so the 2.5 and 97.5
    # percentiles of 4000 draws are -20 and 0.
    reference = [np.array([frame_row(0, 10, 0, 0), frame_row(1, 10, 0, 0)])]
    runs = [np.array([frame_row(0, 8, 0, 2), frame_row(1, 10, 0, 0)])]
    d = paired_difference(runs, reference, "moda", resamples=4000)
    assert d["difference"] == pytest.approx(-10.0)
    assert (d["ci_low"], d["ci_high"]) == pytest.approx((-20.0, 0.0))


def test_paired_difference_refuses_runs_on_other_frames():
    with pytest.raises(ValueError, match="same frames"):
        paired_difference([np.array([frame_row(0, 1, 0, 0)])], [np.array([frame_row(1, 1, 0, 0)])])
