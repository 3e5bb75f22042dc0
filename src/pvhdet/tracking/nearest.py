"""The nearest-neighbour tracker: the floor the motion-model trackers are measured against.

No motion model: each track is where its last detection was. Per frame, confirmed tracks, then
tentative ones, are assigned to the detections by the Hungarian algorithm on ground distance
(most pairs within ``gate_m``, then the least summed distance); an unassigned track survives ``max_misses - 1`` missed frames;
an unassigned detection starts a track, which gets an id (1, 2, ... in order) and returns its
points once it has ``min_hits`` consecutive detections.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pvhdet.tracking.association import assign
from pvhdet.tracking.tracker import Detections, Tracker, TrackPoint


@dataclass
class _Track:
    xy: np.ndarray  # (2,) metres, the last detection
    misses: int = 0
    track_id: int | None = None  # None while tentative
    points: list[tuple[int, float, float, float]] = field(default_factory=list)  # (frame, x, y, score) while tentative


class NearestNeighbourTracker(Tracker):
    """Hungarian assignment to the last detected positions (module docstring)."""

    def __init__(self, gate_m: float = 1.0, min_hits: int = 2, max_misses: int = 4, min_score: float = 0.4) -> None:
        if not gate_m >= 0 or min_hits < 1 or max_misses < 1:
            raise ValueError(f"need gate_m >= 0, min_hits >= 1, max_misses >= 1; got {gate_m}, {min_hits}, {max_misses}")
        self.gate_m, self.min_hits, self.max_misses, self.min_score = gate_m, min_hits, max_misses, min_score
        self.reset()

    def reset(self) -> None:
        self._tracks: list[_Track] = []
        self._next_id = 1
        self._time_s: float | None = None

    def step(self, detections: Detections) -> list[TrackPoint]:
        self._check_time(detections)
        keep = detections.scores >= self.min_score
        xy, scores = detections.xy[keep], detections.scores[keep]  # D x 2 metres, D
        pairs: dict[int, int] = {}  # index in self._tracks -> detection index
        free = np.ones(len(xy), dtype=bool)
        for confirmed in (True, False):  # confirmed tracks first, as the online tracker does
            rows = [i for i, t in enumerate(self._tracks) if (t.track_id is not None) == confirmed]
            cols = np.flatnonzero(free)
            last = np.array([self._tracks[i].xy for i in rows]).reshape(-1, 2)
            dist = np.linalg.norm(last[:, None, :] - xy[cols][None, :, :], axis=-1)  # T x D metres
            for r, c in assign(dist, dist <= self.gate_m):
                pairs[rows[r]] = int(cols[c])
                free[cols[c]] = False
        points, survivors = [], []
        for i, track in enumerate(self._tracks):
            if i in pairs:
                track.xy, track.misses = xy[pairs[i]], 0
                points += self._record(track, detections.frame, float(scores[pairs[i]]))
                survivors.append(track)
            elif track.track_id is not None and track.misses + 1 < self.max_misses:
                track.misses += 1
                survivors.append(track)
        for d in sorted(set(range(len(xy))) - set(pairs.values())):
            track = _Track(xy[d])
            points += self._record(track, detections.frame, float(scores[d]))
            survivors.append(track)
        self._tracks = survivors
        return sorted(points, key=lambda p: (p.frame, p.track_id))

    def _record(self, track: _Track, frame: int, score: float) -> list[TrackPoint]:
        x, y = float(track.xy[0]), float(track.xy[1])
        if track.track_id is not None:
            return [TrackPoint(frame, track.track_id, x, y, score)]
        track.points.append((frame, x, y, score))
        if len(track.points) < self.min_hits:
            return []
        track.track_id, self._next_id = self._next_id, self._next_id + 1
        points = [TrackPoint(f, track.track_id, px, py, s) for f, px, py, s in track.points]
        track.points = []
        return points
