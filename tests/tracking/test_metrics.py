"""MOT metrics (pvhdet.tracking.metrics) on hand-worked sequences.

Conventions in the comments: d = ground distance (m), t = 1 m; a pair can match iff d <= t.
MOTA = 1 - (FN + FP + IDSW) / GT; IDF1 = 2 IDTP / (GT + PRED); MT / ML: matched in > 80 % /
< 20 % of the person's frames. HOTA's similarity is 1 - d / t, matched at alpha iff 1 - d/t >= alpha,
alpha = 0.05, 0.10, ..., 0.95 (19 values); HOTA, DetA, AssA are the means over alpha.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pvhdet.tracking import TrackPoint, frame_tracks, mot_metrics


def people(*rows: tuple[int, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """(ids, xy) of one frame from (id, x, y) rows."""
    return np.array([r[0] for r in rows], np.int64), np.array([r[1:] for r in rows], np.float64).reshape(-1, 2)


# Ground truth: A (id 1) at (0, 0) in frames 0-3, B (id 2) at (5, 0) in frames 0-3, C (id 3) at
# (10, 0) in frames 2-3. Tracker: track 1 follows A at d = 0.12 in frames 0-3; track 2 follows B
# at d = 0.32 in frames 0-1; track 3 is a false positive at (20, 20) in frame 1; B is missed in
# frame 2; track 4 takes B over at d = 0.12 in frame 3 (an ID switch); C is never tracked.
GT = {
    0: people((1, 0, 0), (2, 5, 0)),
    1: people((1, 0, 0), (2, 5, 0)),
    2: people((1, 0, 0), (2, 5, 0), (3, 10, 0)),
    3: people((1, 0, 0), (2, 5, 0), (3, 10, 0)),
}
PRED = {
    0: people((1, 0.12, 0), (2, 5.32, 0)),
    1: people((1, 0.12, 0), (2, 5.32, 0), (3, 20, 20)),
    2: people((1, 0.12, 0)),
    3: people((1, 0.12, 0), (4, 5.12, 0)),
}


def test_hand_worked_sequence():
    m = mot_metrics(GT, PRED)
    # GT dets = 2 + 2 + 3 + 3 = 10; PRED dets = 2 + 3 + 1 + 2 = 8.
    # TP = 4 (A, frames 0-3) + 3 (B, frames 0, 1, 3) = 7; FN = 10 - 7 = 3 (B@2, C@2, C@3);
    # FP = 8 - 7 = 1 (track 3); IDSW = 1 (B: track 2, then track 4).
    assert (m["num_gt_dets"], m["num_pred_dets"], m["TP"], m["FN"], m["FP"], m["IDSW"]) == (10, 8, 7, 3, 1, 1)
    assert (m["num_gt_ids"], m["num_pred_ids"], m["num_frames"]) == (3, 4, 4)
    # MOTA = 1 - (3 + 1 + 1) / 10 = 0.5
    assert m["MOTA"] == pytest.approx(0.5)
    # MOTP = (4 * 0.12 + 2 * 0.32 + 1 * 0.12) / 7 = 1.24 / 7 m
    assert m["MOTP_m"] == pytest.approx(1.24 / 7)
    # Best id mapping: A-1 (4 common frames), B-2 (2; B-4 would give 1), C unmapped: IDTP = 6.
    # IDF1 = 2 * 6 / (10 + 8) = 2/3; IDP = 6 / 8; IDR = 6 / 10.
    assert m["IDF1"] == pytest.approx(2 / 3)
    assert m["IDP"] == pytest.approx(0.75)
    assert m["IDR"] == pytest.approx(0.6)
    # A matched 4/4 = 100 % -> MT; B 3/4 = 75 % -> PT; C 0/2 -> ML.
    assert (m["MT"], m["PT"], m["ML"]) == (1, 1, 1)
    # HOTA. Similarities: d = 0.12 -> 0.88, d = 0.32 -> 0.68.
    # alpha 0.05..0.65 (13 values): all 7 pairs match. DetA = 7 / (7 + 3 + 1) = 7/11.
    #   AssA per pair = TPA / (TPA + FNA + FPA): A-1 = 4 / 4 = 1; B-2 = 2 / (2 + 2 + 0) = 0.5;
    #   B-4 = 1 / (1 + 3 + 0) = 0.25; AssA = (4 * 1 + 2 * 0.5 + 1 * 0.25) / 7 = 0.75.
    # alpha 0.70..0.85 (4 values): only the d = 0.12 pairs: TP = 5, FN = 5, FP = 3, DetA = 5/13;
    #   A-1 = 1, B-4 = 1 / (1 + 3) = 0.25; AssA = (4 * 1 + 1 * 0.25) / 5 = 0.85.
    # alpha 0.90, 0.95 (2 values): no match, DetA = AssA = HOTA = 0.
    assert m["DetA"] == pytest.approx((13 * 7 / 11 + 4 * 5 / 13) / 19)
    assert m["AssA"] == pytest.approx((13 * 0.75 + 4 * 0.85) / 19)
    assert m["HOTA"] == pytest.approx((13 * math.sqrt(7 / 11 * 0.75) + 4 * math.sqrt(5 / 13 * 0.85)) / 19)


@pytest.mark.parametrize(("x", "matched"), [(0.99, True), (1.0, True), (1.01, False)])
def test_match_iff_within_one_metre(x, matched):
    m = mot_metrics({0: people((7, 0, 0))}, {0: people((9, x, 0))})
    assert (m["TP"], m["FP"], m["FN"]) == ((1, 0, 0) if matched else (0, 1, 1))
    assert m["IDF1"] == (1.0 if matched else 0.0)  # the identity metrics use the same rule
    assert m["MOTA"] == (1.0 if matched else -1.0)  # 1 - (0 + 0 + 0) / 1, or 1 - (1 + 1 + 0) / 1


def test_threshold_parameter():
    gt, pred = {0: people((1, 0, 0))}, {0: people((1, 0.6, 0))}
    assert mot_metrics(gt, pred, threshold_m=0.5)["TP"] == 0
    assert mot_metrics(gt, pred, threshold_m=1.0)["TP"] == 1


def test_hota_averages_over_localisation_thresholds():
    # d = 0.52: similarity 0.48, a match at alpha = 0.05..0.45 (9 of 19 values), where the one
    # pair gives DetA = AssA = HOTA = 1; nothing matches above.
    m = mot_metrics({0: people((1, 0, 0))}, {0: people((1, 0, 0.52))})
    assert m["HOTA"] == pytest.approx(9 / 19)
    assert m["DetA"] == pytest.approx(9 / 19)


def test_frames_missing_from_pred_have_no_tracks():
    gt = {0: people((1, 0, 0)), 5: people((1, 0, 0))}
    pred = {0: people((1, 0, 0))}
    m = mot_metrics(gt, pred)
    assert (m["TP"], m["FN"], m["num_frames"]) == (1, 1, 2)
    assert m["MOTA"] == pytest.approx(0.5)  # 1 - 1 / 2
    m = mot_metrics(gt, {}, frames=[0, 5, 10])  # frame 10: in neither
    assert (m["TP"], m["FN"], m["FP"], m["num_frames"], m["ML"]) == (0, 2, 0, 3, 1)
    assert math.isnan(m["MOTP_m"])  # no match


def test_frames_restrict_the_sequence():
    gt = {0: people((1, 0, 0)), 5: people((1, 0, 0))}
    pred = {0: people((1, 0, 0)), 5: people((1, 3, 3))}
    m = mot_metrics(gt, pred, frames=[0])
    assert (m["TP"], m["FP"], m["FN"], m["num_frames"]) == (1, 0, 0, 1)


def test_frame_tracks_groups_points_by_frame():
    points = [TrackPoint(0, 1, 0.5, 1.0, 0.9), TrackPoint(5, 1, 0.6, 1.0, 0.8), TrackPoint(0, 2, 3.0, 4.0, 0.7)]
    grouped = frame_tracks(points)
    assert sorted(grouped) == [0, 5]
    np.testing.assert_array_equal(grouped[0][0], [1, 2])
    np.testing.assert_array_equal(grouped[0][1], [[0.5, 1.0], [3.0, 4.0]])
    np.testing.assert_array_equal(grouped[5][1], [[0.6, 1.0]])


def test_bad_input_is_rejected():
    with pytest.raises(ValueError, match="pred frame 0: ids repeat"):
        mot_metrics({0: people((1, 0, 0))}, {0: people((2, 0, 0), (2, 1, 1))})
    with pytest.raises(ValueError, match="gt frame 3: need N ids"):
        mot_metrics({3: (np.array([1, 2]), np.zeros((1, 2)))}, {})
    with pytest.raises(ValueError, match="threshold_m"):
        mot_metrics({}, {}, threshold_m=0.0)
