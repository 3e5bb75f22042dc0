"""The offline tracker (pvhdet.tracking.OfflineTracker) on hand-made trajectories (dt = 0.5 s)."""

from __future__ import annotations

import numpy as np
import pytest

from pvhdet.tracking import Detections, NearestNeighbourTracker, OfflineTracker, OnlineTracker
from tests.tracking.trajectories import sequence


def test_steps_return_nothing_and_finish_returns_everything():
    frames = sequence(*[[(0.5 * f, 0.0)] for f in range(4)])
    tracker = OfflineTracker()
    assert all(tracker.step(d) == [] for d in frames)
    assert [(p.frame, p.track_id) for p in tracker.finish()] == [(f, 1) for f in range(4)]
    assert tracker.finish() == []  # finishing forgets the frames
    assert OfflineTracker().track(frames) == OfflineTracker().track(frames)


def test_gaps_are_filled_with_smoothed_positions():
    # A noisy walk at 1 m/s along y = 0 for 20 frames, missed in frames 6-9 (2 s): one track with
    # a point at every frame, those of the gap on the line (score 0), and the smoothed positions
    # nearer the truth than the detections.
    rng = np.random.default_rng(0)
    truth = [(0.5 * f, 0.0) for f in range(20)]
    noisy = [[(x + rng.normal(0, 0.1), y + rng.normal(0, 0.1))] for x, y in truth]
    for f in range(6, 10):
        noisy[f] = []
    points = OfflineTracker().track(sequence(*noisy))
    assert [(p.frame, p.track_id) for p in points] == [(f, 1) for f in range(20)]
    assert [p.score for p in points if p.score == 0.0] == [0.0] * 4
    err = [np.hypot(p.x_m - truth[p.frame][0], p.y_m) for p in points]
    raw = [np.hypot(d[0][0] - t[0], d[0][1]) for d, t in zip(noisy, truth) if d]
    assert max(err[6:10]) < 0.25 and np.mean(err) < np.mean(raw)
    # With max_gap_frames 3 the gap is not bridged: two tracks, nothing in between.
    split = OfflineTracker(max_gap_frames=3, max_coast_frames=3).track(sequence(*noisy))
    assert {p.track_id for p in split} == {1, 2} and not any(6 <= p.frame < 10 for p in split)


def test_a_detection_after_a_tracks_end_and_a_miss_is_attached():
    # A walk at 1.2 m/s along y = 0, detected in frames 0-9, missed in 10 and 11, seen once more
    # in 12, then gone. Pass 1 cuts frame 12 off (the backward step of a newborn track is capped
    # at gate_m, 1.5 m, and the person is 1.8 m away); attaching reaches 3 frames beyond the end,
    # so the track goes on to frame 12, its gap filled on the line. With attach_frames 1 it ends at 9.
    truth = [(0.6 * f, 0.0) for f in range(16)]
    frames = [[xy] if f < 10 or f == 12 else [] for f, xy in enumerate(truth)]
    points = OfflineTracker().track(sequence(*frames))
    assert [(p.frame, p.track_id) for p in points] == [(f, 1) for f in range(13)]
    assert max(np.hypot(p.x_m - truth[p.frame][0], p.y_m) for p in points) < 0.05
    assert max(p.frame for p in OfflineTracker(attach_frames=1).track(sequence(*frames))) == 9


def test_isolated_false_positives_are_dropped():
    frames = [[(0.0, 0.0)] for _ in range(6)]
    for f, fp in ((1, (5.0, 5.0)), (3, (-4.0, 8.0)), (4, (9.0, -2.0))):
        frames[f] = [(0.0, 0.0), fp]
    points = OfflineTracker().track(sequence(*frames))
    assert [(p.frame, p.track_id) for p in points] == [(f, 1) for f in range(6)]


def test_ids_in_order_of_first_frame():
    # B appears at frame 0 at x = 5, A at frame 2 at x = 0: B is 1.
    frames = [[(5.0, 0.0)]] * 2 + [[(5.0, 0.0), (0.0, 0.0)]] * 3
    points = OfflineTracker().track(sequence(*frames))
    assert {(p.frame, p.track_id, round(p.x_m)) for p in points if p.frame == 2} == {(2, 1, 5), (2, 2, 0)}


def test_a_long_occlusion_beside_a_neighbour_is_linked_by_motion():
    # P walks +x at 1 m/s along y = 0 and is occluded for frames 8-13 (3 s, longer than the online
    # tracker coasts); Q stands still at (6, 1.2), near where P comes back out. Linking on motion
    # joins P's two tracklets (id 1 throughout, the gap filled); the online tracker gives P a new id.
    frames = [[(0.5 * f, 0.0), (6.0, 1.2)] for f in range(24)]
    for f in range(8, 14):
        frames[f] = [(6.0, 1.2)]
    points = OfflineTracker().track(sequence(*frames))
    p_ids = {p.track_id for p in points if abs(p.y_m) < 0.6}
    assert p_ids == {1} and len([p for p in points if p.track_id == 1]) == 24
    online = OnlineTracker().track(sequence(*frames))
    assert len({p.track_id for p in online if abs(p.y_m) < 0.6}) == 2


def test_time_must_increase():
    tracker = OfflineTracker()
    tracker.step(Detections(0, 1.0, np.zeros((0, 2)), np.zeros(0)))
    with pytest.raises(ValueError, match="not after"):
        tracker.step(Detections(5, 1.0, np.zeros((0, 2)), np.zeros(0)))


@pytest.mark.parametrize("tracker", [OfflineTracker, OnlineTracker, NearestNeighbourTracker])
def test_each_sequence_is_tracked_on_its_own_with_ids_going_on(tracker):
    """Two test scenes: one walker, then two walkers, the first of whom goes on exactly where
    scene 1's walker stopped, at the next frame time: tracked as one sequence it would be one
    track; track_each keeps the scenes apart, and scene 2's ids follow scene 1's."""
    first = sequence(*[[(0.5 * f, 0.0)] for f in range(6)])
    second = [
        Detections(d.frame + 100, d.time_s + 3.0, d.xy, d.scores) for d in sequence(*[[(3.0 + 0.5 * f, 0.0), (0.0, 5.0 + 0.5 * f)] for f in range(6)])
    ]
    points = tracker().track_each([first, second])
    ids = {scene: {p.track_id for p in points if (p.frame >= 100) == scene} for scene in (False, True)}
    assert ids[False] == {1} and ids[True] == {2, 3}, ids
    assert len(tracker().track(first + second)) == len(points) and len({p.track_id for p in tracker().track(first + second)}) == 2


@pytest.mark.parametrize("tracker", [OfflineTracker, OnlineTracker, NearestNeighbourTracker])
def test_sequences_without_people(tracker):
    empty = [Detections(f, 0.5 * f, np.zeros((0, 2)), np.zeros(0)) for f in range(3)]
    assert tracker().track([]) == [] and tracker().track(empty) == []
    once = [Detections(0, 0.0, np.array([[1.0, 2.0]]), np.ones(1)), *empty[1:]]
    assert tracker().track(once) == []  # one detection is never a track (min 2)


def test_a_link_is_refused_beyond_link_gate_m():
    # P stands at the origin for frames 0-2 and is missed for 5 frames (beyond max_coast_frames,
    # so only linking can bridge it); someone stands at (dx, 0) for frames 8-10. Both velocities
    # are ~0, so the two sides moved to the middle of the gap are dx apart, and with three
    # detections each the velocity is too uncertain for the Mahalanobis gate to refuse: the
    # metre gate decides (2.5 m by default, where the link's own cost already refuses 2.4 m).
    def tracks(dx: float, **kwargs) -> int:
        frames = [[(0.0, 0.0)]] * 3 + [[]] * 5 + [[(dx, 0.0)]] * 3
        return len({p.track_id for p in OfflineTracker(**kwargs).track(sequence(*frames))})

    assert tracks(1.6) == 1
    assert tracks(1.4, link_gate_m=1.5) == 1 and tracks(1.6, link_gate_m=1.5) == 2
    assert tracks(0.9, link_gate_m=1.0) == 1 and tracks(1.1, link_gate_m=1.0) == 2


def test_the_link_cost_is_a_student_t_likelihood():
    # Two candidate links between hand-made states, dt ~ 0 so that predicting to the middle of the
    # gap changes nothing: the difference is end - start and its covariance the sum of the two.
    # The difference of the two links' costs is -2 x the difference of their log-densities under
    # scipy's multivariate t with link_nu degrees of freedom (the constants cancel); a very large
    # link_nu gives the Gaussian's.
    from scipy.stats import multivariate_normal, multivariate_t

    m_end = np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 1.0, 0.0]])
    m_start = np.array([[0.1, 0.05, 1.0, 0.1], [0.3, 0.4, 0.2, 1.0]])  # near the line; a sharp turn
    p = np.diag([0.01, 0.01, 0.05, 0.05])
    p_end, p_start, dt = np.stack([p, 2 * p]), np.stack([p, p]), np.array([1e-9, 1e-9])
    delta, cov = m_end - m_start, p_end + p_start
    for nu, density in ((30.0, lambda k: multivariate_t(np.zeros(4), cov[k], df=30.0)), (1e12, lambda k: multivariate_normal(np.zeros(4), cov[k]))):
        d2, cost = OfflineTracker(link_nu=nu)._link_costs(m_end, p_end, m_start, p_start, dt)
        logpdf = [density(k).logpdf(delta[k]) for k in range(2)]
        assert d2 == pytest.approx([delta[k] @ np.linalg.solve(cov[k], delta[k]) for k in range(2)], rel=1e-6)
        assert cost[1] - cost[0] == pytest.approx(-2 * (logpdf[1] - logpdf[0]), rel=1e-6)
