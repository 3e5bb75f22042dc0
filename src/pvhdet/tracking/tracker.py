"""The tracker contract: per-frame ground-plane detections in, identities over time out.

A tracker consumes :class:`Detections`, one frame at a time in increasing time, and emits
:class:`TrackPoint` records of its tracks. Frames carry their time in seconds: frame numbers map
to time differently per source (:class:`pvhdet.data.formats.FrameClock`) and a sequence may skip
frames, so motion models are predicted over the real elapsed time.

The trackers: :class:`pvhdet.tracking.online.OnlineTracker` (frame by frame, for video),
:class:`pvhdet.tracking.offline.OfflineTracker` (the whole sequence at once) and
:class:`pvhdet.tracking.nearest.NearestNeighbourTracker` (no motion model: the floor).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np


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

    ``reset()`` forgets every track and frame; the next track gets id 1. ``step(detections)``
    consumes the next frame, whose time must be later than the previous frame's (ValueError
    otherwise), and returns the track points that this frame makes known, sorted by (frame,
    track_id): those of ``detections.frame`` and earlier points that it settles (a track
    confirmed now, a gap now bridged), so a point's frame may precede the step's. An offline
    tracker returns none. ``finish()`` ends the sequence and returns the points not yet
    returned (an offline tracker: all of them). Over a sequence every (frame, track_id) is
    returned once. ``track(frames)`` resets, steps through ``frames``, finishes and returns
    every point, sorted by (frame, track_id); ``track_each(sequences)`` tracks several sequences
    (test scenes, say) each on its own. Track ids are positive integers.
    """

    online: bool = True  # whether ``step`` returns each frame's points at that frame

    @abstractmethod
    def reset(self) -> None: ...

    @abstractmethod
    def step(self, detections: Detections) -> list[TrackPoint]: ...

    def finish(self) -> list[TrackPoint]:
        return []

    def track(self, frames: Iterable[Detections]) -> list[TrackPoint]:
        self.reset()
        points = [point for detections in frames for point in self.step(detections)]
        points += self.finish()
        return sorted(points, key=lambda p: (p.frame, p.track_id))

    def track_each(self, sequences: Iterable[Iterable[Detections]]) -> list[TrackPoint]:
        """:meth:`track` on each sequence, in the order given: no track spans two sequences, and the
        ids go on from one to the next (sequence k's ids follow the largest of the sequences before
        it), so they are distinct over all of them. Sorted by (sequence, frame, track_id)."""
        out: list[TrackPoint] = []
        offset = 0  # the largest id so far
        for frames in sequences:
            points = [TrackPoint(p.frame, p.track_id + offset, p.x_m, p.y_m, p.score) for p in self.track(frames)]
            offset = max((p.track_id for p in points), default=offset)
            out += points
        return out

    def _check_time(self, detections: Detections) -> float:
        """The seconds since the previous frame (0 for the first; the clock is kept in
        ``self._time_s``, which ``reset`` must set to None); ValueError when time does not increase."""
        previous = getattr(self, "_time_s", None)
        if previous is not None and not detections.time_s > previous:
            raise ValueError(f"frame {detections.frame}: time {detections.time_s} s is not after the previous frame's {previous} s")
        self._time_s = detections.time_s
        return 0.0 if previous is None else detections.time_s - previous
