"""The trackers on Wildtrack's real annotations perturbed like a detector (tests/tracking/perturbed.py):
all 400 frames, 313 people, 10 cm noise, 10 % dropped, one false positive per frame.

Measured on seeds 0-4 (the README's table has the per-seed numbers): offline IDF1 0.945-0.955,
MOTA 0.961-0.964, 58-69 ID switches; online IDF1 0.909-0.935, MOTA 0.939-0.947, 127-153; the
nearest-neighbour floor IDF1 0.62-0.68, MOTA 0.79-0.80, 639-681. The floors below leave ~0.01 of margin under the worst seed and are failed by a
tracker that does not associate and by the right positions with identities shuffled.
"""

from __future__ import annotations

import numpy as np
import pytest

from pvhdet.tracking import NearestNeighbourTracker, OfflineTracker, OnlineTracker, frame_tracks, mot_metrics
from tests.tracking.perturbed import GOAL_SEEDS, perturbed_like_a_detector, wildtrack_truth

# tracker: (IDF1 >=, MOTA >=, IDSW <) on every seed
FLOORS = {
    OfflineTracker: (0.93, 0.95, 85),
    OnlineTracker: (0.90, 0.93, 165),
    NearestNeighbourTracker: (0.58, 0.75, 800),
}


@pytest.fixture(scope="module")
def truth(wildtrack_root):
    return wildtrack_truth(wildtrack_root)


def tracked(truth, tracker, seed: int):
    """(track points, MOT metrics) of ``tracker`` on the case with noise seed ``seed``."""
    points = tracker().track(perturbed_like_a_detector(truth, seed))
    return points, mot_metrics(truth, frame_tracks(points), frames=sorted(truth))


@pytest.fixture(scope="module")
def seed_0(truth):
    """Every tracker's (points, metrics) on seed 0, computed once for the tests below."""
    return {tracker: tracked(truth, tracker, 0) for tracker in FLOORS}


@pytest.mark.parametrize("tracker", list(FLOORS), ids=lambda t: t.__name__)
def test_floors_on_seed_0(seed_0, tracker):
    m = seed_0[tracker][1]
    print(tracker.__name__, {k: round(m[k], 4) for k in ("HOTA", "MOTA", "IDF1", "IDSW")})
    assert m["num_gt_dets"] == 9518 and m["num_gt_ids"] == 313
    idf1, mota, idsw = FLOORS[tracker]
    assert m["IDF1"] >= idf1 and m["MOTA"] >= mota and m["IDSW"] < idsw, m


def test_motion_beats_the_floor(seed_0):
    offline, online, floor = (seed_0[t][1] for t in (OfflineTracker, OnlineTracker, NearestNeighbourTracker))
    assert offline["IDF1"] > online["IDF1"] - 0.01 and online["IDF1"] > floor["IDF1"] + 0.1
    assert offline["IDSW"] < online["IDSW"] < floor["IDSW"]


def test_offline_on_the_noise_free_annotations(truth):
    """The annotations themselves, nothing dropped, moved or added: what the offline tracker loses
    here is the annotations' own identity changes and jumps (README, Tracking; measured IDF1 0.963,
    MOTA 0.983, deterministic). A link cost of 1.0 per missing frame instead of 2.3 joined people
    who left to others who came in near that spot later: IDF1 0.949."""
    exact = perturbed_like_a_detector(truth, 0, drop=0.0, noise_m=0.0, false_per_frame=0)
    m = mot_metrics(truth, frame_tracks(OfflineTracker().track(exact)), frames=sorted(truth))
    assert m["IDF1"] >= 0.96 and m["MOTA"] >= 0.975, m


def test_the_floors_fail_trackers_that_do_not_track(truth, seed_0):
    """A new id per detection (no association; first 100 frames, as all 400 make the identity
    matching slow) and the offline tracks with identities shuffled within each frame."""
    detections = perturbed_like_a_detector(truth, 0)
    unassociated = OnlineTracker(gate=0.0, gate_m=0.0, min_hits=1, handover_m=0.0).track(detections[:100])
    m = mot_metrics(truth, frame_tracks(unassociated), frames=sorted(truth)[:100])
    assert m["IDF1"] < 0.8 and m["IDSW"] > 250
    rng = np.random.default_rng(0)
    tracks = frame_tracks(seed_0[OfflineTracker][0])
    shuffled = {f: (rng.permutation(ids), xy) for f, (ids, xy) in tracks.items()}
    m = mot_metrics(truth, shuffled, frames=sorted(truth))
    assert m["IDF1"] < 0.8 and m["MOTA"] < 0.8 and m["IDSW"] > 250


@pytest.mark.slow
@pytest.mark.parametrize("tracker", list(FLOORS), ids=lambda t: t.__name__)
def test_floors_on_every_goal_seed(truth, tracker):
    for seed in GOAL_SEEDS[1:]:
        m = tracked(truth, tracker, seed)[1]
        idf1, mota, idsw = FLOORS[tracker]
        assert m["IDF1"] >= idf1 and m["MOTA"] >= mota and m["IDSW"] < idsw, (seed, m)


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="issue 25's goal for the offline tracker (IDF1 >= 0.95 on every seed, < 40 ID switches) is not reached: IDF1 0.945-0.955, 58-69",
)
def test_offline_reaches_the_issue_goal(truth):
    for seed in GOAL_SEEDS:
        m = tracked(truth, OfflineTracker, seed)[1]
        assert m["IDF1"] >= 0.95 and m["MOTA"] >= 0.92 and m["IDSW"] < 40, (seed, m)
