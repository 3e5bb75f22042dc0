"""The tracking-error diagnostic (tests/tracking/errors.py) on a hand-worked case."""

from __future__ import annotations

import numpy as np

from pvhdet.tracking import Detections, OfflineTracker, TrackPoint, frame_tracks, mot_metrics
from tests.tracking.errors import error_causes, oracle_points


def test_misses_and_false_positives_are_split_by_cause():
    """Person 7 at frames 0-2, detected at 0 and 2 (dropped at 1); person 8 at frame 1 only,
    detected. The tracker's points: person 7 at frames 0 and 1 (frame 1 filled), none at frame 2;
    nothing for person 8; a filled point far away at frame 2. So: 7's frame 2 missed though
    detected (its last frame), 8 missed though detected (first frame: a one-frame track is first),
    one filled false positive; 7's dropped frame 1 was filled, not missed."""
    truth = {
        0: (np.array([7]), np.array([[0.0, 0.0]])),
        1: (np.array([7, 8]), np.array([[0.5, 0.0], [5.0, 5.0]])),
        2: (np.array([7]), np.array([[1.0, 0.0]])),
    }
    detections = [
        Detections(0, 0.0, [[0.0, 0.0]], [1.0]),
        Detections(1, 0.5, [[5.0, 5.0]], [1.0]),
        Detections(2, 1.0, [[1.0, 0.0], [9.0, 9.0]], [1.0, 1.0]),
    ]
    identities = [np.array([7]), np.array([8]), np.array([7, -1])]
    points = [TrackPoint(0, 1, 0.0, 0.0, 1.0), TrackPoint(1, 1, 0.5, 0.0, 0.0), TrackPoint(2, 2, 20.0, 20.0, 0.0)]
    assert error_causes(truth, detections, identities, points) == {
        "false positive, filled": 1,
        "missed, detected, first frame": 1,
        "missed, detected, last frame": 1,
    }
    oracle = oracle_points(detections, identities, OfflineTracker().motion)
    assert sorted((p.frame, p.track_id) for p in oracle) == [(0, 7), (1, 7), (1, 8), (2, 7)]  # the false positive left out
    scores = mot_metrics(truth, frame_tracks(oracle), frames=[0, 1, 2])
    assert scores["IDF1"] == 1.0 and scores["MOTA"] == 1.0
