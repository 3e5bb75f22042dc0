"""The online tracker: frame by frame, as ``pvhdet video`` runs it.

Tracking by detection with one constant-velocity Kalman filter per track
(:mod:`pvhdet.tracking.kalman`), gated by what each filter knows (:func:`associate`: its own
Mahalanobis gate, capped in metres) and assigned by the Hungarian algorithm; detections
associated in two stages by score (ByteTrack, Y. Zhang et al. 2022): low-score detections only
extend existing tracks, never start one; a new track confirmed where a track has coasted since
the new one's birth continues that track's id (a hand-over).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pvhdet.tracking.association import assign, associate
from pvhdet.tracking.kalman import ConstantVelocityKalman, MotionModel
from pvhdet.tracking.tracker import Detections, Tracker, TrackPoint


@dataclass
class _Track:
    """One hypothesis: its filter, its run of hits and misses, and its points so far."""

    filter: ConstantVelocityKalman
    hits: int = 1  # detections matched so far (consecutive: a tentative track dies at its first miss)
    track_id: int | None = None  # None while tentative
    points: list[tuple[int, float, float, float]] = field(default_factory=list)  # (frame, x, y, score), tentative only
    last: tuple[int, float, float, float] | None = None  # (frame, time s, x, y) of the last update
    coasted: list[tuple[int, float]] = field(default_factory=list)  # (frame, time s) missed since then


class OnlineTracker(Tracker):
    """Online constant-velocity Kalman tracking by detection on the ground plane.

    Per frame, in order:

    1. Detections with ``score < min_score`` are dropped; those with ``score >= high_score`` are
       *high*, the others *low*.
    2. Every track's filter is predicted over the real time since the previous frame.
    3. Confirmed tracks, then tentative tracks, are assigned to the high detections; then the
       confirmed tracks still unassigned to the low detections. Each assignment is
       :func:`pvhdet.tracking.association.associate`: a pair needs a squared Mahalanobis distance
       ``<= gate`` under the track's predicted position distribution and a ground distance
       ``<= gate_m``; the most pairs, then the least summed distance. Confirmed tracks going
       first means a new hypothesis never takes a detection an established track could explain.
    4. An assigned track's filter is updated with its detection. A tentative track is confirmed
       by its ``min_hits``-th consecutive hit and then gets an id: a coasting track's (step 7)
       or the next new one (1, 2, ... in order of confirmation; tracks confirmed at the same
       frame in order of birth); its tentative points are returned with the confirming frame's.
       A confirmed track found again after missed frames also returns points for those frames
       (``fill_gaps``), on the straight line between its positions before and after the gap, at
       the frames' times.
    5. An unassigned tentative track is deleted; an unassigned confirmed track coasts on its
       prediction and is deleted at its ``max_misses``-th consecutive miss.
    6. Every unassigned high detection starts a tentative track at its position with zero
       velocity; unassigned low detections are dropped.
    7. **Hand-over**: a tentative track reaching its ``min_hits``-th hit is matched (the
       Hungarian method on ground distance, the most pairs first) to the confirmed tracks that
       have coasted since before its first frame, whose predicted position is within
       ``handover_m`` of its position. A matched one takes the coasting track's id, which is
       ended, and returns the missed frames before its own first on the straight line (with
       ``fill_gaps``); the others get new ids. This is the person whose next detection the
       coasting track refused (it lies off the track's motion, beyond its Mahalanobis gate, and
       a new track was born on it); ``handover_m`` 0 turns it off.

    A point's position is the filter's mean after the update (metres), its score its
    detection's (0 for a filled gap).

    Defaults, for pedestrians seen at 2 fps with ~0.1 m detection noise, chosen on Wildtrack's
    annotations perturbed like a detector (tests/tracking/perturbed.py, seed 0): ``gate`` 16
    (chi-square, 2 dof; 9.21 loses 0.06 IDF1) capped at ``gate_m`` 1.5 m (1 m loses 0.025: a
    newborn track, velocity unknown up to ``velocity_std`` 1.5 m/s, misses a fast second step;
    without the Mahalanobis gate, 1.5 m loses 0.09 in the crowd); ``accel_std`` 0.3 m/s^2
    (people walk at nearly constant velocity); ``min_hits`` 2 (an isolated false positive never
    gets an id); ``max_misses`` 4 (1.5 s of coasting); ``min_score`` 0.4, pvhdet's decoder
    threshold, and ``high_score`` 0.5. ``handover_m`` 2 m, chosen on seeds 0 and 1 (1 / 1.5 / 2 /
    3 m: IDF1 +0.0 / +0.5 / +1.1 / +0.9 over both), then checked on seeds 2-4: over seeds 0-4
    IDF1 +0.0072 [+0.0025, +0.0119] (paired t), 127-153 ID switches instead of 144-178, MOTA
    +0.003; at 15 cm noise +0.023 (seeds 0, 1); noise-free +0.002; with 20 % dropped -0.001.
    """

    def __init__(
        self,
        gate: float = 16.0,
        gate_m: float = 1.5,
        min_hits: int = 2,
        max_misses: int = 4,
        min_score: float = 0.4,
        high_score: float = 0.5,
        fill_gaps: bool = True,
        handover_m: float = 2.0,
        accel_std: float = 0.3,
        measurement_std: float = 0.1,
        velocity_std: float = 1.5,
    ) -> None:
        if not (gate >= 0 and gate_m >= 0 and handover_m >= 0):
            raise ValueError(f"gate, gate_m and handover_m must be >= 0, got {gate}, {gate_m} and {handover_m}")
        if min_hits < 1 or max_misses < 1:
            raise ValueError(f"min_hits and max_misses must be >= 1, got {min_hits} and {max_misses}")
        if not min_score <= high_score:
            raise ValueError(f"min_score must be <= high_score, got {min_score} and {high_score}")
        self.gate = gate
        self.gate_m = gate_m
        self.min_hits = min_hits
        self.max_misses = max_misses
        self.min_score = min_score
        self.high_score = high_score
        self.fill_gaps = fill_gaps
        self.handover_m = handover_m
        self.motion = MotionModel(accel_std, measurement_std, velocity_std)
        self.reset()

    def reset(self) -> None:
        self._tracks: list[_Track] = []  # in order of birth
        self._next_id = 1
        self._time_s: float | None = None  # time of the previous frame

    def step(self, detections: Detections) -> list[TrackPoint]:
        """One frame of the steps in the class docstring; see :class:`Tracker` for the contract."""
        dt = self._check_time(detections)
        keep = detections.scores >= self.min_score
        xy, scores = detections.xy[keep], detections.scores[keep]  # D x 2 metres, D
        high = scores >= self.high_score  # D

        for track in self._tracks:
            track.filter.predict(dt)
        assigned: dict[int, int] = {}  # index in self._tracks -> detection index
        taken = np.zeros(len(xy), dtype=bool)  # D
        for confirmed, pool in ((True, high), (False, high), (True, ~high)):
            rows = [i for i, t in enumerate(self._tracks) if (t.track_id is not None) == confirmed and i not in assigned]
            cols = np.flatnonzero(pool & ~taken)
            for r, c in associate([self._tracks[i].filter for i in rows], xy[cols], self.gate, self.gate_m):
                assigned[rows[r]] = int(cols[c])
                taken[cols[c]] = True

        points: list[TrackPoint] = []
        survivors: list[_Track] = []
        for i, track in enumerate(self._tracks):
            if i in assigned:
                d = assigned[i]
                track.filter.update(xy[d])
                track.hits += 1
                points += self._record(track, detections, float(scores[d]))
                survivors.append(track)
            elif track.track_id is not None and len(track.coasted) + 1 < self.max_misses:
                track.coasted.append((detections.frame, detections.time_s))
                survivors.append(track)
        for d in np.flatnonzero(~taken & high):
            track = _Track(self.motion.filter(xy[d]))
            points += self._record(track, detections, float(scores[d]))
            survivors.append(track)
        confirming = [t for t in survivors if t.track_id is None and t.hits >= self.min_hits]  # in order of birth
        ended = self._hand_over(confirming, [t for t in survivors if t.track_id is not None and t.coasted])
        for track in confirming:
            points += self._confirm(track, ended.get(id(track)))
        gone = {id(t) for t in ended.values()}
        self._tracks = [t for t in survivors if id(t) not in gone]
        return sorted(points, key=lambda p: (p.frame, p.track_id))

    def _record(self, track: _Track, detections: Detections, score: float) -> list[TrackPoint]:
        """Add ``track``'s point at this frame. Returns the points now known: none while tentative
        (kept for :meth:`_confirm`), then one per hit, with the filled gap before it."""
        x, y = (float(v) for v in track.filter.xy)
        frame = detections.frame
        gap, track.coasted = track.coasted, []
        previous, track.last = track.last, (frame, detections.time_s, x, y)
        if track.track_id is None:
            track.points.append((frame, x, y, score))
            return []
        return [*self._filled(track.track_id, previous, gap, detections.time_s, (x, y)), TrackPoint(frame, track.track_id, x, y, score)]

    def _filled(
        self, track_id: int, previous: tuple | None, gap: list[tuple[int, float]], time_s: float, xy: tuple[float, float]
    ) -> list[TrackPoint]:
        """With ``fill_gaps``, points for the missed frames ``gap`` ((frame, time s) each) on the straight
        line from ``previous`` (frame, time s, x, y) to ``xy`` at ``time_s``."""
        if not (self.fill_gaps and gap and previous is not None):
            return []
        _, t0, x0, y0 = previous
        weights = [(t - t0) / (time_s - t0) for _, t in gap]
        return [TrackPoint(f, track_id, x0 + w * (xy[0] - x0), y0 + w * (xy[1] - y0), 0.0) for (f, _), w in zip(gap, weights)]

    def _hand_over(self, confirming: list[_Track], coasting: list[_Track]) -> dict[int, _Track]:
        """Which coasting confirmed track each track confirmed now continues (by ``id()`` of the
        confirmed one): a coasting track missed at every frame since the new one's first, its
        prediction within ``handover_m`` of the new one's position; the most pairs, then the least
        summed distance (the Hungarian method)."""
        if not (self.handover_m > 0 and confirming and coasting):
            return {}
        now = np.array([t.filter.xy for t in confirming])  # N x 2 metres
        predicted = np.array([t.filter.xy for t in coasting])  # C x 2 metres
        dist = np.linalg.norm(now[:, None] - predicted[None], axis=-1)  # N x C
        before = np.array([[c.last[0] < t.points[0][0] for c in coasting] for t in confirming])  # N x C
        return {id(confirming[r]): coasting[c] for r, c in assign(dist, before & (dist <= self.handover_m))}

    def _confirm(self, track: _Track, ended: _Track | None) -> list[TrackPoint]:
        """Give a track at its ``min_hits``-th hit its id (the ``ended`` track's, which it
        continues, or the next one) and return its tentative points (after those of the ended
        track's missed frames before them)."""
        first = track.points[0]
        filled = []
        if ended is None:
            track.track_id, self._next_id = self._next_id, self._next_id + 1
        else:
            track.track_id = ended.track_id
            before = [(f, t) for f, t in ended.coasted if f < first[0]]
            first_time = dict(ended.coasted)[first[0]]  # the ended track coasted at the new one's first frame
            filled = self._filled(track.track_id, ended.last, before, first_time, first[1:3])
        points = [TrackPoint(f, track.track_id, px, py, s) for f, px, py, s in track.points]
        track.points = []
        return filled + points
