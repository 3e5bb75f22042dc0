"""The tracking-error diagnostic (tests/tracking/errors.py) on a hand-worked case."""

from __future__ import annotations

import numpy as np

from pvhdet.tracking import Detections, OfflineTracker, TrackPoint, frame_tracks, mot_metrics
from tests.tracking.errors import error_causes, oracle_points, switch_causes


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


def test_identity_switches_are_split_by_cause():
    """Frames 0-3. Person 1 walks along y = 0 (0.5 m a frame) and is followed by track 10 until
    frame 2, where track 20 takes them while track 10 goes on elsewhere: a swap. Person 5 likewise
    at frame 1 (track 90 goes on 5 m away, 91 takes them): a second swap. Person 2 stands at
    (0, 5), tracked by 30 until it ends after frame 1 and 40 takes over at frame 2: a track ended.
    Person 3 is annotated at (0, -5), then 3 m away at frame 1 (an annotation jump), where track 60
    (not 50) is: an annotated jump. Person 4 keeps track 70 at frame 1 although track 80 is nearer
    (a match is continued first): no switch. Person 1's frame 3 stays on track 20."""
    truth = {
        0: (np.array([1, 2, 3, 4, 5]), np.array([[0.0, 0.0], [0.0, 5.0], [0.0, -5.0], [10.0, 0.0], [20.0, 0.0]])),
        1: (np.array([1, 2, 3, 4, 5]), np.array([[0.5, 0.0], [0.0, 5.0], [3.0, -5.0], [10.2, 0.0], [20.0, 0.0]])),
        2: (np.array([1, 2]), np.array([[1.0, 0.0], [0.0, 5.0]])),
        3: (np.array([1]), np.array([[1.5, 0.0]])),
    }
    points = [
        TrackPoint(0, 10, 0.0, 0.0, 1.0), TrackPoint(1, 10, 0.5, 0.0, 1.0), TrackPoint(2, 10, 1.0, 3.0, 1.0),
        TrackPoint(2, 20, 1.0, 0.1, 1.0), TrackPoint(3, 20, 1.5, 0.0, 1.0),
        TrackPoint(0, 30, 0.0, 5.0, 1.0), TrackPoint(1, 30, 0.0, 5.0, 1.0), TrackPoint(2, 40, 0.0, 5.0, 1.0),
        TrackPoint(0, 50, 0.0, -5.0, 1.0), TrackPoint(1, 60, 3.0, -5.0, 1.0),
        TrackPoint(0, 70, 10.0, 0.0, 1.0), TrackPoint(1, 70, 10.5, 0.0, 1.0), TrackPoint(1, 80, 10.2, 0.0, 1.0),
        TrackPoint(0, 90, 20.0, 0.0, 1.0), TrackPoint(1, 90, 25.0, 0.0, 1.0), TrackPoint(1, 91, 20.0, 0.0, 1.0),
    ]  # fmt: skip
    assert switch_causes(truth, points) == {"annotated jump": 1, "swap": 2, "track ended": 1}
    # The same tracks, continued in the CLEAR way, are counted as TrackEval counts them.
    assert mot_metrics(truth, frame_tracks(points), frames=[0, 1, 2, 3])["IDSW"] == 4
