"""The online tracker (pvhdet.tracking.OnlineTracker) on hand-made trajectories (dt = 0.5 s
unless said otherwise)."""

from __future__ import annotations

import numpy as np
import pytest

from pvhdet.tracking import Detections, NearestNeighbourTracker, OfflineTracker, OnlineTracker
from tests.tracking.trajectories import ids_by_frame, owner, sequence


@pytest.mark.parametrize("tracker", [OnlineTracker, OfflineTracker])
def test_people_crossing_paths_keep_their_ids(tracker):
    # P walks +x along y = 0, Q walks +y along x = 0, both at 1 m/s; P passes the crossing at
    # t = 2 s, Q at t = 2.5 s. At t = 2.5 s, Q's detection is at (0, 0), where P was 0.5 s earlier:
    # matching on last positions would give it to P (P-Q 0.0 m + Q-P 0.71 m < 0.5 m + 0.5 m);
    # constant velocity predicts P at (0.5, 0) and Q at (0, 0), and keeps the ids.
    times = np.arange(9) * 0.5
    people = {"P": [(t - 2.0, 0.0) for t in times], "Q": [(0.0, t - 2.5) for t in times]}
    frames = sequence(*([p, q] for p, q in zip(people["P"], people["Q"])))
    points = tracker().track(frames)
    assert len(points) == 18  # both confirmed at their 2nd frame, the 1st back-filled
    for frame in range(9):
        assert ids_by_frame(points)[frame].keys() == {1, 2}
        assert owner(points, people, frame, 1) == "P"  # born first (P: x = -2 comes before Q: x = 0)
        assert owner(points, people, frame, 2) == "Q"
    floor = NearestNeighbourTracker().track(frames)  # without a motion model the ids swap
    assert {owner(floor, people, f, 1) for f in range(9)} == {"P", "Q"}


def test_a_missed_frame_keeps_the_id_and_is_filled():
    # One person walking +x at 1 m/s, undetected in frame 3: when found again at frame 4 the
    # track also returns frame 3, halfway between its frames 2 and 4 (x = 1.5), score 0.
    walk = [[(0.5 * f, 0.0)] for f in range(6)]
    walk[3] = []
    tracker = OnlineTracker(max_misses=2)
    emitted = [[(p.frame, p.track_id) for p in tracker.step(d)] for d in sequence(*walk)]
    assert emitted == [[], [(0, 1), (1, 1)], [(2, 1)], [], [(3, 1), (4, 1)], [(5, 1)]]
    points = OnlineTracker(max_misses=2).track(sequence(*walk))
    filled = next(p for p in points if p.frame == 3)
    assert filled.score == 0.0 and filled.x_m == pytest.approx(1.5, abs=0.02) and filled.y_m == pytest.approx(0.0)
    unfilled = OnlineTracker(max_misses=2, fill_gaps=False).track(sequence(*walk))
    assert [(p.frame, p.track_id) for p in unfilled] == [(0, 1), (1, 1), (2, 1), (4, 1), (5, 1)]


def test_death_after_max_misses():
    # A person standing at (1, 1), undetected for 2 frames: with max_misses = 2 the track dies at
    # the 2nd miss, so the same spot starts a new track (id 2), though its distance is 0.
    stand = [[(1.0, 1.0)]] * 3 + [[]] * 2 + [[(1.0, 1.0)]] * 2
    points = OnlineTracker(max_misses=2).track(sequence(*stand))
    assert [(p.frame, p.track_id) for p in points] == [(0, 1), (1, 1), (2, 1), (5, 2), (6, 2)]
    # With one more allowed miss it survives the 2 frames.
    points = OnlineTracker(max_misses=3).track(sequence(*stand))
    assert {p.track_id for p in points} == {1}


def test_a_single_false_positive_never_becomes_a_track():
    frames = [[(0.0, 0.0)] for _ in range(5)]
    frames[2] = [(0.0, 0.0), (5.0, 5.0)]  # spurious detection in frame 2 only
    points = OnlineTracker(min_hits=2).track(sequence(*frames))
    assert [(p.frame, p.track_id) for p in points] == [(f, 1) for f in range(5)]
    assert all(abs(p.x_m) < 0.01 and abs(p.y_m) < 0.01 for p in points)


def test_birth_after_min_hits_back_fills_the_tentative_points():
    tracker = OnlineTracker(min_hits=3)
    frames = sequence(*[[(0.0, 0.0)]] * 4)
    emitted = [[(p.frame, p.track_id) for p in tracker.step(d)] for d in frames]
    assert emitted == [[], [], [(0, 1), (1, 1), (2, 1)], [(3, 1)]]


def test_confirmation_needs_consecutive_hits():
    # Detected in frames 0, 1, missed in 2, detected in 3, 4, 5: the first tentative track dies at
    # its miss; a new one is confirmed at frame 5 with min_hits = 3.
    frames = [[(0.0, 0.0)]] * 6
    frames[2] = []
    points = OnlineTracker(min_hits=3).track(sequence(*frames))
    assert [(p.frame, p.track_id) for p in points] == [(3, 1), (4, 1), (5, 1)]


def test_ids_follow_confirmation_order():
    # A at (0, 0) is seen in frame 0, missed in 1 and seen again from 2; B at (5, 0) is seen from
    # frame 1. With min_hits = 2, B is confirmed at frame 2 and A at frame 3: B gets id 1.
    frames = [[(0.0, 0.0)], [(5.0, 0.0)], [(0.0, 0.0), (5.0, 0.0)], [(0.0, 0.0), (5.0, 0.0)]]
    points = OnlineTracker(min_hits=2).track(sequence(*frames))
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
    points = OnlineTracker(gate_m=0.7).track(frames)
    assert [(p.frame, p.track_id) for p in points] == [(0, 1), (5, 1), (10, 1), (25, 1), (30, 1)]


def test_low_scores_are_ignored_and_scores_are_reported():
    # A at (0, 0) with scores 0.9, 0.8, 0.45, 0.7; B at (5, 5) always at 0.3. min_score = 0.5
    # (and high_score 0.5): B is never seen, A is missed in frame 2.
    frames = sequence(*[[(0.0, 0.0), (5.0, 5.0)]] * 4, scores=[[0.9, 0.3], [0.8, 0.3], [0.45, 0.3], [0.7, 0.3]])
    points = OnlineTracker(min_score=0.5, fill_gaps=False).track(frames)
    assert [(p.frame, p.track_id, p.score) for p in points] == [(0, 1, 0.9), (1, 1, 0.8), (3, 1, 0.7)]


def test_time_must_increase():
    tracker = OnlineTracker()
    tracker.step(Detections(0, 1.0, np.zeros((0, 2)), np.zeros(0)))
    with pytest.raises(ValueError, match="not after"):
        tracker.step(Detections(5, 1.0, np.zeros((0, 2)), np.zeros(0)))


def test_bad_detections_are_rejected():
    with pytest.raises(ValueError, match="N x 2"):
        Detections(0, 0.0, np.zeros((3, 3)), np.zeros(3))
    with pytest.raises(ValueError, match="finite"):
        Detections(0, 0.0, np.array([[np.nan, 0.0]]), np.ones(1))


def test_reset_restarts_ids():
    tracker = OnlineTracker(min_hits=1)
    frames = sequence([(0.0, 0.0)], [(0.0, 0.0)])
    assert tracker.track(frames) == tracker.track(frames)  # track() resets: ids start at 1 again


def test_low_scores_only_extend_confirmed_tracks():
    # ByteTrack's second stage. A at (0, 0) scores 0.9, 0.9, then 0.45 (between min_score 0.4 and
    # high_score 0.6) in frames 2-3: A's track takes them. B at (5, 5) scores 0.45 throughout:
    # low scores start no track, so B never gets one. A one-stage tracker at min_score 0.6 loses
    # A's frames 2-3.
    frames = sequence(*[[(0.0, 0.0), (5.0, 5.0)]] * 4, scores=[[0.9, 0.45], [0.9, 0.45], [0.45, 0.45], [0.45, 0.45]])
    points = OnlineTracker(min_score=0.4, high_score=0.6).track(frames)
    assert [(p.frame, p.track_id, p.score) for p in points] == [(0, 1, 0.9), (1, 1, 0.9), (2, 1, 0.45), (3, 1, 0.45)]
    one_stage = OnlineTracker(min_score=0.6, high_score=0.6).track(frames)
    assert [p.frame for p in one_stage] == [0, 1]


def test_a_newborn_track_catches_a_fast_second_step():
    # A runner at 2.6 m/s: 1.3 m per 0.5 s frame. A newborn track's velocity is unknown
    # (velocity_std 1.5 m/s), so its Mahalanobis gate reaches the 1.3 m step; a fixed 1 m gate
    # (the nearest-neighbour floor) breaks the track at every step: no id ever confirmed.
    run = [[(1.3 * f, 0.0)] for f in range(6)]
    points = OnlineTracker().track(sequence(*run))
    assert [(p.frame, p.track_id) for p in points] == [(f, 1) for f in range(6)]
    assert NearestNeighbourTracker(gate_m=1.0).track(sequence(*run)) == []


def test_a_walking_track_refuses_a_detection_off_its_motion():
    # P walks +x at 1 m/s along y = 0 for 8 frames; in frame 5 P is missed and a false positive
    # sits at (2.4, 0.85), 0.85 m beside P's predicted (2.5, 0) and 0.94 m from P's last (2, 0). P's track knows its velocity
    # (after 5 detections its predicted position has a std of ~0.16 m): the false positive's
    # squared Mahalanobis distance (~22) is beyond the gate (16) though it is within 1 m, so the
    # track coasts and its frame-5 point is filled on P's line. The floor takes it.
    frames = [[(0.5 * f, 0.0)] for f in range(8)]
    frames[5] = [(2.4, 0.85)]
    online = {p.frame: (p.x_m, p.y_m) for p in OnlineTracker().track(sequence(*frames)) if p.track_id == 1}
    assert online[5] == pytest.approx((2.5, 0.0), abs=0.05)
    floor = {p.frame: (p.x_m, p.y_m) for p in NearestNeighbourTracker().track(sequence(*frames)) if p.track_id == 1}
    assert floor[5] == pytest.approx((2.4, 0.85))


def test_a_new_track_on_a_refused_detection_takes_over_the_coasting_id():
    # P walks +x at 1 m/s along y = 0 for 5 frames, then (from frame 5 on) 1.2 m to the side at
    # the same pace: the walking track's Mahalanobis gate refuses the side step, so a new track
    # is born there at frame 5 while P's track coasts. Confirmed at frame 6, 1.2 m from the
    # coasting track's prediction (within handover_m 2 m), it continues P's id; without the
    # hand-over it is a second id.
    frames = [[(0.5 * f, 0.0)] for f in range(5)] + [[(0.5 * f, 1.2)] for f in range(5, 9)]
    points = OnlineTracker().track(sequence(*frames))
    assert [(p.frame, p.track_id) for p in points] == [(f, 1) for f in range(9)]
    assert ids_by_frame(points)[5][1] == pytest.approx((2.5, 1.2), abs=0.02)
    off = OnlineTracker(handover_m=0.0).track(sequence(*frames))
    assert [(p.frame, p.track_id) for p in off] == [(f, 1) for f in range(5)] + [(f, 2) for f in range(5, 9)]


def test_a_hand_over_fills_the_frames_missed_before_the_new_track():
    # As above, but P is missed at frame 5 and then seen 1.8 m to the side, beyond what the
    # coasting track can reach (gate_m 1.5 m): the new track born at frame 6 takes P's id at its
    # confirmation (frame 7), and frame 5 is filled halfway between (2, 0) at t = 2 s and the new
    # track's first point (3, 1.8) at t = 3 s, score 0.
    frames = [[(0.5 * f, 0.0)] for f in range(5)] + [[]] + [[(0.5 * f, 1.8)] for f in range(6, 9)]
    tracker = OnlineTracker()
    emitted = [[(p.frame, p.track_id) for p in tracker.step(d)] for d in sequence(*frames)]
    assert emitted[5:] == [[], [], [(5, 1), (6, 1), (7, 1)], [(8, 1)]]
    points = OnlineTracker().track(sequence(*frames))
    filled = next(p for p in points if p.frame == 5)
    assert filled.score == 0.0 and (filled.x_m, filled.y_m) == pytest.approx((2.5, 0.9), abs=0.02)


def test_no_hand_over_beyond_handover_m_or_to_a_track_seen_since():
    # A new track 2.5 m beside P's coasting track (beyond 2 m) gets its own id; so does Q, born
    # 1.2 m beside P at frame 5, where P is still detected, and confirmed at frame 6, where P is
    # missed: P's track has not coasted since Q's birth, so Q is someone else.
    beside = [[(0.5 * f, 0.0)] for f in range(5)] + [[(0.5 * f, 2.5)] for f in range(5, 9)]
    points = OnlineTracker().track(sequence(*beside))
    assert {p.track_id for p in points if p.frame >= 5} == {2}
    both = [[(0.5 * f, 0.0)] for f in range(5)] + [[(2.5, 0.0), (2.5, 1.2)], [(3.0, 1.2)], [(3.5, 0.0), (3.5, 1.2)]]
    points = ids_by_frame(OnlineTracker().track(sequence(*both)))
    assert all(points[f][2] == pytest.approx((0.5 * f, 1.2), abs=0.05) for f in (5, 6, 7))
    assert points[7][1] == pytest.approx((3.5, 0.0), abs=0.05)
