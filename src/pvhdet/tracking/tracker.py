"""Trackers: per-frame ground-plane detections in, identities over time out.

A tracker consumes :class:`Detections`, one frame at a time in increasing time, and emits
:class:`TrackPoint` records of confirmed tracks. Frames carry their time in seconds: frame
numbers map to time differently per dataset (its layout's ``frame_rate``: Wildtrack numbers
10 fps video frames and annotates every fifth, MultiviewX annotates every frame at 2 fps) and a
sequence may skip frames, so the motion model is predicted over the real elapsed time.

:class:`KalmanTracker` is tracking by detection with one constant-velocity Kalman filter per
track (:mod:`pvhdet.tracking.kalman`) and Hungarian assignment on ground distance.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linear_sum_assignment

from pvhdet.tracking.kalman import ConstantVelocityKalman


@dataclass(frozen=True)
class Detections:
    """The detections of one frame, taken at ``time_s`` seconds (any origin)."""

    frame: int
    time_s: float
    xy: np.ndarray  # N x 2 world metres
    scores: np.ndarray  # N, detector confidence

    def __post_init__(self) -> None:
        xy = np.asarray(self.xy, dtype=np.float64)
        xy = xy.reshape(0, 2) if xy.size == 0 else xy
        scores = np.asarray(self.scores, dtype=np.float64).reshape(-1)
        if xy.ndim != 2 or xy.shape[1] != 2 or len(scores) != len(xy):
            raise ValueError(f"frame {self.frame}: need N x 2 xy and N scores, got {xy.shape} and {scores.shape}")
        if not (np.isfinite(xy).all() and np.isfinite(scores).all() and np.isfinite(self.time_s)):
            raise ValueError(f"frame {self.frame}: time, positions and scores must be finite")
        object.__setattr__(self, "xy", xy)
        object.__setattr__(self, "scores", scores)


@dataclass(frozen=True)
class TrackPoint:
    """Where confirmed track ``track_id`` is at ``frame``, and the score of its detection there."""

    frame: int
    track_id: int
    x_m: float
    y_m: float
    score: float


class Tracker(ABC):
    """The tracker contract.

    ``reset()`` forgets every track; the next confirmed track gets id 1. ``step(detections)``
    consumes the next frame, whose time must be later than the previous frame's, and returns the
    track points that this frame makes known, sorted by (frame, track_id): those of
    ``detections.frame`` and, for a track confirmed at this frame, its earlier points (so a
    point's frame may precede the step's).
    ``track(frames)`` resets, steps through ``frames`` and returns every point, sorted by
    (frame, track_id).
    """

    @abstractmethod
    def reset(self) -> None: ...

    @abstractmethod
    def step(self, detections: Detections) -> list[TrackPoint]: ...

    def track(self, frames: Iterable[Detections]) -> list[TrackPoint]:
        self.reset()
        points = [point for detections in frames for point in self.step(detections)]
        return sorted(points, key=lambda p: (p.frame, p.track_id))


@dataclass
class _Track:
    """One hypothesis: its filter, its run of hits and misses, and its points so far."""

    filter: ConstantVelocityKalman
    hits: int = 1  # detections matched so far (consecutive: a tentative track dies at its first miss)
    misses: int = 0  # consecutive frames without a matched detection
    track_id: int | None = None  # None while tentative
    points: list[tuple[int, float, float, float]] = field(default_factory=list)  # (frame, x, y, score), tentative only


class KalmanTracker(Tracker):
    """Constant-velocity Kalman tracking by detection on the ground plane.

    Per frame, in order:

    1. Detections with ``score < min_score`` are dropped.
    2. Every track's filter is predicted over the real time since the previous frame.
    3. Confirmed tracks, then tentative tracks, are assigned to the remaining detections by the
       Hungarian algorithm on the ground distance between predicted and detected positions. No
       pair farther apart than ``gate_m`` is assigned; among the assignments with the most pairs
       within the gate, the one of least total distance is taken. Confirmed tracks going first
       means a new hypothesis never takes a detection an established track could explain.
    4. An assigned track's filter is updated with its detection. A tentative track is confirmed
       by its ``min_hits``-th consecutive hit and then gets the next id (ids 1, 2, ... in order
       of confirmation; tracks confirmed at the same frame in order of birth). Its tentative
       points are back-filled: they are returned along with the confirming frame's point.
    5. An unassigned tentative track is deleted; an unassigned confirmed track coasts on its
       prediction and is deleted at its ``max_misses``-th consecutive miss (it survives
       ``max_misses - 1`` missed frames). Coasting frames produce no point.
    6. Every unassigned detection starts a tentative track at its position with zero velocity.

    A point's position is the filter's mean after the update (metres), its score the score of
    the detection it was updated with.

    Defaults are for pedestrians seen at 2 fps with ~0.1 m detection noise. They were chosen on
    plateaus, not peaks, of a sweep on Wildtrack's ground truth perturbed like a detector (the
    check in tests/test_tracking.py, with seeds 1-3; the test itself uses seed 0):

    - ``accel_std`` 0.3 m/s^2: people walk at nearly constant velocity; the median |second
      difference| per axis of Wildtrack's annotated positions is 0.3 m/s^2 (annotation jitter
      included). Values 0.2-0.4 score within 0.01 IDF1 of each other; 1 m/s^2 loses ~0.1 IDF1,
      the filter then following the noise.
    - ``gate_m`` 1 m, the MOT match distance: at 2 fps a walker (up to ~1.5-2 m/s) moves
      <= 1 m per frame, so a newborn track (zero velocity) still catches its second detection.
      Wider gates let tracks take neighbours' detections in the crowd (5 % of Wildtrack's
      people have a neighbour within 0.55 m).
    - ``velocity_std`` 1.5 m/s: a newborn track's velocity is unknown up to walking speeds.
    - ``min_hits`` 2 (1 s): an isolated false positive never gets an id; 3 loses more short
      tracks than it removes false ones.
    - ``max_misses`` 4: a track coasts through 3 missed frames (1.5 s of occlusion or detector
      misses) and no longer, before a coasting prediction wanders into someone else's detection.
    - ``min_score`` 0.4: pvhdet's decoder threshold (``model.decode.threshold``).
    """

    def __init__(
        self,
        gate_m: float = 1.0,
        min_hits: int = 2,
        max_misses: int = 4,
        min_score: float = 0.4,
        accel_std: float = 0.3,
        measurement_std: float = 0.1,
        velocity_std: float = 1.5,
    ) -> None:
        if not gate_m >= 0:
            raise ValueError(f"gate_m must be >= 0, got {gate_m}")
        if min_hits < 1 or max_misses < 1:
            raise ValueError(f"min_hits and max_misses must be >= 1, got {min_hits} and {max_misses}")
        if not (accel_std > 0 and measurement_std > 0 and velocity_std > 0):
            raise ValueError("accel_std, measurement_std and velocity_std must be > 0")
        self.gate_m = gate_m
        self.min_hits = min_hits
        self.max_misses = max_misses
        self.min_score = min_score
        self.accel_std = accel_std
        self.measurement_std = measurement_std
        self.velocity_std = velocity_std
        self.reset()

    def reset(self) -> None:
        self._tracks: list[_Track] = []  # in order of birth
        self._next_id = 1
        self._time_s: float | None = None  # time of the previous frame

    def step(self, detections: Detections) -> list[TrackPoint]:
        """One frame of the steps in the class docstring; see :class:`Tracker` for the contract."""
        if self._time_s is not None and not detections.time_s > self._time_s:
            when = f"time {detections.time_s} s is not after the previous frame's {self._time_s} s"
            raise ValueError(f"frame {detections.frame}: {when}")
        dt = 0.0 if self._time_s is None else detections.time_s - self._time_s
        self._time_s = detections.time_s
        keep = detections.scores >= self.min_score
        xy, scores = detections.xy[keep], detections.scores[keep]  # D x 2 metres, D

        for track in self._tracks:
            track.filter.predict(dt)
        assigned: dict[int, int] = {}  # index in self._tracks -> detection index
        taken = np.zeros(len(xy), dtype=bool)  # D
        for confirmed in (True, False):
            rows = [i for i, t in enumerate(self._tracks) if (t.track_id is not None) == confirmed]
            cols = np.flatnonzero(~taken)
            predicted = np.array([self._tracks[i].filter.xy for i in rows]).reshape(-1, 2)
            for r, c in assign(predicted, xy[cols], self.gate_m):
                assigned[rows[r]] = int(cols[c])
                taken[cols[c]] = True

        points: list[TrackPoint] = []
        survivors: list[_Track] = []
        for i, track in enumerate(self._tracks):
            if i in assigned:
                d = assigned[i]
                track.filter.update(xy[d])
                track.hits += 1
                track.misses = 0
                points += self._record(track, detections.frame, float(scores[d]))
                survivors.append(track)
            elif track.track_id is not None and track.misses + 1 < self.max_misses:
                track.misses += 1
                survivors.append(track)
        for d in np.flatnonzero(~taken):
            track = _Track(ConstantVelocityKalman(xy[d], self.accel_std, self.measurement_std, self.velocity_std))
            points += self._record(track, detections.frame, float(scores[d]))
            survivors.append(track)
        self._tracks = survivors
        return sorted(points, key=lambda p: (p.frame, p.track_id))

    def _record(self, track: _Track, frame: int, score: float) -> list[TrackPoint]:
        """Add ``track``'s point at ``frame``; confirm it on its ``min_hits``-th hit. Returns the
        points now known: none while tentative, all its points at confirmation, then one per hit."""
        x, y = track.filter.xy
        if track.track_id is None:
            track.points.append((frame, float(x), float(y), score))
            if track.hits < self.min_hits:
                return []
            track.track_id = self._next_id
            self._next_id += 1
            points = [TrackPoint(f, track.track_id, px, py, s) for f, px, py, s in track.points]
            track.points = []
            return points
        return [TrackPoint(frame, track.track_id, float(x), float(y), score)]


def assign(predicted: np.ndarray, detected: np.ndarray, gate_m: float) -> list[tuple[int, int]]:
    """Hungarian assignment of T x 2 predicted positions to D x 2 detections (metres).

    Returns (row, col) pairs at ground distance ``<= gate_m``: the assignment with the most such
    pairs and, among those, the least total distance.
    """
    if len(predicted) == 0 or len(detected) == 0:
        return []
    dist = np.linalg.norm(predicted[:, None, :] - detected[None, :, :], axis=-1)  # T x D
    allowed = dist <= gate_m
    penalty = (min(dist.shape) + 1) * gate_m + 1.0  # exceeds any sum of allowed distances
    rows, cols = linear_sum_assignment(np.where(allowed, dist, penalty))
    return [(int(r), int(c)) for r, c in zip(rows, cols) if allowed[r, c]]
