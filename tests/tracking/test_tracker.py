"""Ground-plane tracking (pvhdet.tracking): the Kalman filter, the tracker on hand-made
trajectories, the track and detection files, and a check on Wildtrack's real annotations."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pvhdet.data.formats import WILDTRACK, load_index
from pvhdet.errors import DatasetError
from pvhdet.tracking import (
    ConstantVelocityKalman,
    Detections,
    KalmanTracker,
    TrackPoint,
    frame_tracks,
    mot_metrics,
    read_detections,
    read_tracks_csv,
    read_tracks_json,
    write_tracks_csv,
    write_tracks_json,
)


def sequence(*frames: list[tuple[float, float]], dt: float = 0.5, scores: list[list[float]] | None = None) -> list[Detections]:
    """Frames 0, 1, 2, ... at ``dt`` seconds apart, each a list of detected (x, y), score 1."""
    return [
        Detections(f, f * dt, np.array(xy, np.float64).reshape(-1, 2), np.ones(len(xy)) if scores is None else scores[f])
        for f, xy in enumerate(frames)
    ]


def ids_by_frame(points: list[TrackPoint]) -> dict[int, dict[int, tuple[float, float]]]:
    """{frame: {track_id: (x, y)}}"""
    out: dict[int, dict[int, tuple[float, float]]] = {}
    for p in points:
        out.setdefault(p.frame, {})[p.track_id] = (p.x_m, p.y_m)
    return out


def owner(points: list[TrackPoint], people: dict[str, list[tuple[float, float]]], frame: int, track_id: int) -> str:
    """The person whose position at ``frame`` is nearest to track ``track_id``'s point there."""
    xy = ids_by_frame(points)[frame][track_id]
    return min(people, key=lambda name: np.hypot(*np.subtract(people[name][frame], xy)))


# --------------------------------------------------------------------------------------------
# The filter, by hand


def test_kalman_predict_hand_worked():
    kf = ConstantVelocityKalman(np.array([1.0, 2.0]), accel_std=2.0, measurement_std=0.1, velocity_std=1.5)
    kf.mean[2:] = (0.5, -1.0)
    kf.predict(2.0)
    # mean: (1 + 2 * 0.5, 2 + 2 * -1, 0.5, -1)
    np.testing.assert_allclose(kf.mean, [2.0, 0.0, 0.5, -1.0])
    # per axis, P = diag(0.01, 2.25), q = accel_std^2 = 4, dt = 2:
    # Pxx = 0.01 + dt^2 * 2.25 + q * dt^4 / 4 = 0.01 + 9 + 16 = 25.01
    # Pxv = dt * 2.25 + q * dt^3 / 2 = 4.5 + 16 = 20.5;  Pvv = 2.25 + q * dt^2 = 18.25
    expected = np.array([[25.01, 0, 20.5, 0], [0, 25.01, 0, 20.5], [20.5, 0, 18.25, 0], [0, 20.5, 0, 18.25]])
    np.testing.assert_allclose(kf.cov, expected)


def test_kalman_update_hand_worked():
    kf = ConstantVelocityKalman(np.array([0.0, 0.0]), accel_std=1.0, measurement_std=0.1, velocity_std=1.5)
    kf.update(np.array([1.0, 0.0]))
    # P = diag(0.01, 0.01, 2.25, 2.25), R = 0.01: position gain 0.01 / (0.01 + 0.01) = 0.5, velocity
    # gain 0 (no position-velocity covariance yet); posterior position variance (1 - 0.5) * 0.01.
    np.testing.assert_allclose(kf.mean, [0.5, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(np.diag(kf.cov), [0.005, 0.005, 2.25, 2.25])


# --------------------------------------------------------------------------------------------
# The tracker on hand-made trajectories (dt = 0.5 s unless said otherwise)


def test_people_crossing_paths_keep_their_ids():
    # P walks +x along y = 0, Q walks +y along x = 0, both at 1 m/s; P passes the crossing at
    # t = 2 s, Q at t = 2.5 s. At t = 2.5 s, Q's detection is at (0, 0), where P was 0.5 s earlier:
    # matching on last positions would give it to P (P-Q 0.0 m + Q-P 0.71 m < 0.5 m + 0.5 m);
    # constant velocity predicts P at (0.5, 0) and Q at (0, 0), and keeps the ids.
    times = np.arange(9) * 0.5
    people = {"P": [(t - 2.0, 0.0) for t in times], "Q": [(0.0, t - 2.5) for t in times]}
    points = KalmanTracker().track(sequence(*([p, q] for p, q in zip(people["P"], people["Q"]))))
    assert len(points) == 18  # both confirmed at their 2nd frame, the 1st back-filled
    for frame in range(9):
        assert ids_by_frame(points)[frame].keys() == {1, 2}
        assert owner(points, people, frame, 1) == "P"  # born first (detection order in frame 0)
        assert owner(points, people, frame, 2) == "Q"


def test_a_missed_frame_keeps_the_id():
    # One person walking +x at 1 m/s, undetected in frame 3.
    walk = [[(0.5 * f, 0.0)] for f in range(6)]
    walk[3] = []
    points = KalmanTracker(max_misses=2).track(sequence(*walk))
    assert [(p.frame, p.track_id) for p in points] == [(0, 1), (1, 1), (2, 1), (4, 1), (5, 1)]


def test_death_after_max_misses():
    # A person standing at (1, 1), undetected for 2 frames: with max_misses = 2 the track dies at
    # the 2nd miss, so the same spot starts a new track (id 2), though its distance is 0.
    stand = [[(1.0, 1.0)]] * 3 + [[]] * 2 + [[(1.0, 1.0)]] * 2
    points = KalmanTracker(max_misses=2).track(sequence(*stand))
    assert [(p.frame, p.track_id) for p in points] == [(0, 1), (1, 1), (2, 1), (5, 2), (6, 2)]
    # With one more allowed miss it survives the 2 frames.
    points = KalmanTracker(max_misses=3).track(sequence(*stand))
    assert {p.track_id for p in points} == {1}


def test_a_single_false_positive_never_becomes_a_track():
    frames = [[(0.0, 0.0)] for _ in range(5)]
    frames[2] = [(0.0, 0.0), (5.0, 5.0)]  # spurious detection in frame 2 only
    points = KalmanTracker(min_hits=2).track(sequence(*frames))
    assert [(p.frame, p.track_id) for p in points] == [(f, 1) for f in range(5)]
    assert all(abs(p.x_m) < 0.01 and abs(p.y_m) < 0.01 for p in points)


def test_birth_after_min_hits_back_fills_the_tentative_points():
    tracker = KalmanTracker(min_hits=3)
    frames = sequence(*[[(0.0, 0.0)]] * 4)
    emitted = [[(p.frame, p.track_id) for p in tracker.step(d)] for d in frames]
    assert emitted == [[], [], [(0, 1), (1, 1), (2, 1)], [(3, 1)]]


def test_confirmation_needs_consecutive_hits():
    # Detected in frames 0, 1, missed in 2, detected in 3, 4, 5: the first tentative track dies at
    # its miss; a new one is confirmed at frame 5 with min_hits = 3.
    frames = [[(0.0, 0.0)]] * 6
    frames[2] = []
    points = KalmanTracker(min_hits=3).track(sequence(*frames))
    assert [(p.frame, p.track_id) for p in points] == [(3, 1), (4, 1), (5, 1)]


def test_ids_follow_confirmation_order():
    # A at (0, 0) is seen in frame 0, missed in 1 and seen again from 2; B at (5, 0) is seen from
    # frame 1. With min_hits = 2, B is confirmed at frame 2 and A at frame 3: B gets id 1.
    frames = [[(0.0, 0.0)], [(5.0, 0.0)], [(0.0, 0.0), (5.0, 0.0)], [(0.0, 0.0), (5.0, 0.0)]]
    points = KalmanTracker(min_hits=2).track(sequence(*frames))
    by_frame = ids_by_frame(points)
    assert 0 not in by_frame  # A's first sighting died tentative
    assert by_frame[1] == {1: pytest.approx((5.0, 0.0))}
    assert by_frame[2][2] == pytest.approx((0.0, 0.0))


def test_prediction_uses_the_real_time_step():
    # Walking +x at 1 m/s, seen at t = 0, 0.5, 1.0 s, then (after 1.5 s without a frame) at
    # t = 2.5 and 3.0 s; Wildtrack numbering, 0.1 s per frame number. The 0.7 m gate admits the
    # newborn track's 0.5 m first step. At t = 2.5 s only a prediction over the real 1.5 s
    # reaches x = 2.5 (it gives 2.49); one step per frame (0.5 s, as counting frames would give)
    # stops at 1.5, 1 m short: the track would break and a new id start.
    times = [0.0, 0.5, 1.0, 2.5, 3.0]
    frames = [Detections(round(t * 10), t, np.array([[t, 0.0]]), np.ones(1)) for t in times]
    points = KalmanTracker(gate_m=0.7).track(frames)
    assert [(p.frame, p.track_id) for p in points] == [(0, 1), (5, 1), (10, 1), (25, 1), (30, 1)]


def test_low_scores_are_ignored_and_scores_are_reported():
    # A at (0, 0) with scores 0.9, 0.8, 0.45, 0.7; B at (5, 5) always at 0.3. min_score = 0.5:
    # B is never seen, A is missed in frame 2.
    frames = sequence(*[[(0.0, 0.0), (5.0, 5.0)]] * 4, scores=[[0.9, 0.3], [0.8, 0.3], [0.45, 0.3], [0.7, 0.3]])
    points = KalmanTracker(min_score=0.5).track(frames)
    assert [(p.frame, p.track_id, p.score) for p in points] == [(0, 1, 0.9), (1, 1, 0.8), (3, 1, 0.7)]


def test_time_must_increase():
    tracker = KalmanTracker()
    tracker.step(Detections(0, 1.0, np.zeros((0, 2)), np.zeros(0)))
    with pytest.raises(ValueError, match="not after"):
        tracker.step(Detections(5, 1.0, np.zeros((0, 2)), np.zeros(0)))


def test_bad_detections_are_rejected():
    with pytest.raises(ValueError, match="N x 2"):
        Detections(0, 0.0, np.zeros((3, 3)), np.zeros(3))
    with pytest.raises(ValueError, match="finite"):
        Detections(0, 0.0, np.array([[np.nan, 0.0]]), np.ones(1))


def test_reset_restarts_ids():
    tracker = KalmanTracker(min_hits=1)
    frames = sequence([(0.0, 0.0)], [(0.0, 0.0)])
    assert tracker.track(frames) == tracker.track(frames)  # track() resets: ids start at 1 again


# --------------------------------------------------------------------------------------------
# Files

POINTS = [
    TrackPoint(0, 1, 1.25, -3.5, 0.9),
    TrackPoint(0, 2, 4.0, 7.1234, 0.55),
    TrackPoint(10, 1, 1.5, -3.25, 0.875),
]


def test_tracks_csv_round_trip(tmp_path):
    path = tmp_path / "tracks.csv"
    write_tracks_csv(path, POINTS)
    assert path.read_text().splitlines() == [
        "frame,track_id,x_m,y_m,score",
        "0,1,1.2500,-3.5000,0.9000",
        "0,2,4.0000,7.1234,0.5500",
        "10,1,1.5000,-3.2500,0.8750",
    ]
    assert read_tracks_csv(path) == POINTS


def test_tracks_json_round_trip(tmp_path):
    path = tmp_path / "tracks.json"
    write_tracks_json(path, POINTS, frames=[0, 5, 10])
    records = json.loads(path.read_text())
    assert [r["frame"] for r in records] == [0, 5, 10]
    assert records[1] == {"frame": 5, "tracks": []}  # a frame without tracks
    assert records[0]["tracks"][1] == {"track_id": 2, "x_m": 4.0, "y_m": 7.1234, "score": 0.55}
    assert read_tracks_json(path) == POINTS


def test_read_detections(tmp_path):
    path = tmp_path / "detections.csv"
    path.write_text("frame,x_m,y_m,grid_x,grid_y,score\n0,1.0,2.0,160,440,0.9\n10,-1.5,0.25,60,370,0.6\n0,3.0,4.0,240,520,0.7\n")
    frames = read_detections(path, frame_rate=10.0, frames=[0, 5, 10])
    assert [(d.frame, d.time_s) for d in frames] == [(0, 0.0), (5, 0.5), (10, 1.0)]
    np.testing.assert_array_equal(frames[0].xy, [[1.0, 2.0], [3.0, 4.0]])
    np.testing.assert_array_equal(frames[0].scores, [0.9, 0.7])
    assert frames[1].xy.shape == (0, 2)  # no line: no detections
    np.testing.assert_array_equal(frames[2].xy, [[-1.5, 0.25]])


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("frame,x_m,y_m,score\n0,1,2,0.5\n", "line 1: expected the header"),
        ("frame,x_m,y_m,grid_x,grid_y,score\n0,1,2,3,4,0.5\n0,1,abc,3,4,0.5\n", "line 3: y_m must be a number"),
        ("frame,x_m,y_m,grid_x,grid_y,score\n0,1,2,3,4\n", "line 2: expected 6 fields"),
        ("frame,x_m,y_m,grid_x,grid_y,score\n\n1.5,1,2,3,4,0.5\n", "line 3: frame must be an integer"),
        ("frame,x_m,y_m,grid_x,grid_y,score\n0,1,2,3,4,nan\n", "line 2: score must be finite"),
    ],
)
def test_malformed_detections_name_file_and_line(tmp_path, text, problem):
    path = tmp_path / "detections.csv"
    path.write_text(text)
    with pytest.raises(DatasetError) as info:
        read_detections(path, frame_rate=2.0)
    assert str(path) in str(info.value)
    assert problem in str(info.value)


def test_malformed_tracks_files(tmp_path):
    path = tmp_path / "tracks.csv"
    path.write_text("frame,track_id,x_m,y_m,score\n0,-1,0,0,1\n")
    with pytest.raises(DatasetError, match="line 2: track_id must be >= 0"):
        read_tracks_csv(path)
    path = tmp_path / "tracks.json"
    path.write_text('[{"frame": 0, "tracks": [{"track_id": 1, "x_m": "a", "y_m": 0, "score": 1}]}]')
    with pytest.raises(DatasetError, match="record 0 \\(frame 0\\), track 0: x_m must be a finite number"):
        read_tracks_json(path)


# --------------------------------------------------------------------------------------------
# Real annotations: Wildtrack's 400 frames (0.5 s apart), perturbed like a detector

SEED = 0


def test_wildtrack_ground_truth_perturbed_like_a_detector(wildtrack_root):
    """Ground truth + 10 cm noise per coordinate, 10 % of people dropped, one false positive per
    frame anywhere on the grid (x in [-3, 9), y in [-9, 27) m), tracked with the defaults.

    Floors: noise-free ground truth through the tracker reaches IDF1 0.97, MOTA 0.99, 80 ID
    switches (the annotations have jumps > 1 m between frames and a few identity errors); this
    perturbation gives IDF1 0.83-0.88, MOTA 0.86-0.88, HOTA 0.69-0.73, 140-190 ID switches over
    seeds 0-4. The floors (IDF1, MOTA > 0.8, HOTA > 0.6, IDSW < 250) leave that margin and are
    failed by a tracker that does not associate (gate 0 and min_hits 1: a new id per detection;
    IDF1 0.05, MOTA 0.01, 1812 ID switches in 100 frames) and by the right positions with
    identities shuffled within each frame (IDF1 0.11, MOTA 0.08, 7579 ID switches).
    """
    index = load_index(wildtrack_root, WILDTRACK)
    annotations = {f: index.annotation(f) for f in index.frames}
    gt = {f: (a.person_id, a.xy) for f, a in annotations.items()}
    rng = np.random.default_rng(SEED)
    detections = []
    for f in index.frames:  # 0, 5, ..., 1995: 0.1 s per frame number
        xy = annotations[f].xy
        kept = xy[rng.random(len(xy)) >= 0.1]
        noisy = kept + rng.normal(0.0, 0.1, kept.shape)
        false_positive = rng.uniform((-3.0, -9.0), (9.0, 27.0), (1, 2))
        xy = np.concatenate([noisy, false_positive])
        detections.append(Detections(f, f * 0.1, xy, np.ones(len(xy))))

    points = KalmanTracker().track(detections)
    m = mot_metrics(gt, frame_tracks(points), frames=index.frames)
    print({k: round(m[k], 4) for k in ("IDF1", "MOTA", "HOTA", "DetA", "AssA", "IDSW", "MOTP_m")})
    assert m["num_gt_dets"] == sum(len(a.person_id) for a in annotations.values())
    assert m["IDF1"] > 0.8 and m["MOTA"] > 0.8 and m["HOTA"] > 0.6 and m["IDSW"] < 250

    # No association (gate 0, every detection confirmed at once: a new id per detection), on the
    # first 100 frames (on all 400 its ~9,000 ids make the identity matching take seconds).
    unassociated = KalmanTracker(gate_m=0.0, min_hits=1).track(detections[:100])
    unassociated_m = mot_metrics(gt, frame_tracks(unassociated), frames=index.frames[:100])
    assert unassociated_m["IDF1"] < 0.8 and unassociated_m["MOTA"] < 0.8 and unassociated_m["IDSW"] > 250

    shuffled: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    for f, (ids, xy) in frame_tracks(points).items():
        shuffled[f] = (rng.permutation(ids), xy)
    shuffled_m = mot_metrics(gt, shuffled, frames=index.frames)
    assert shuffled_m["IDF1"] < 0.8 and shuffled_m["MOTA"] < 0.8 and shuffled_m["IDSW"] > 250
