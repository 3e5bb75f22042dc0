"""The offline tracker: every frame at once, identities by global association.

Three passes over the whole sequence (:class:`OfflineTracker`):

1. **Tracklets, forward and backward**: frame to frame, each tracklet's constant-velocity
   Kalman filter (predicted over the real time step) is assigned to the next frame's detections
   (:func:`pvhdet.tracking.association.associate`: the filter's Mahalanobis gate ``gate``,
   capped at ``gate_m`` metres; tracklets with a known velocity first); a tracklet coasts
   through up to ``max_coast_frames`` missed frames. This is run forward in time and again
   backward in time, and a detection keeps its successor only where both runs agree: where one
   direction's choice depended on not yet knowing the other side (people crossing, a false
   positive in the place of a missed detection), the tracklets are cut, for the next pass.
2. **Linking**: every tracklet's end is joined to at most one later tracklet's start, across up
   to ``max_gap_frames`` missing frames, by one global assignment (the Hungarian method; on a
   one-to-one linking problem it is the min-cost flow). A link compares the two sides' motion:
   the state at the end (filtered over the whole first tracklet) and the state at the start
   (filtered backward over the whole second one), both predicted to the middle of the gap.
   Position and velocity together give a squared Mahalanobis distance ``d2`` under their summed
   covariance (gated at ``link_gate``, and the positions at ``link_gate_m`` metres apart); its
   cost is the negative log-likelihood (twice it, constants left out) of a multivariate Student t
   with ``link_nu`` degrees of freedom, ``(link_nu + 4) ln(1 + d2 / link_nu) + ln det`` (people's
   motion is heavy-tailed: a Gaussian's ``d2 + ln det`` makes one sharp turn cost more than two
   wrong links), plus ``gap_cost`` per missing frame. The
   assignment takes the links of least summed ``cost - link_cost`` (only links cheaper than
   ``link_cost``). Tracklets shorter than
   ``min_tracklet`` (isolated false positives, mostly) are dropped before linking.
3. **Smoothing**: each chain of linked tracklets is one track. The detections of the short
   tracklets dropped before linking join a track where it has none (inside it or up to
   ``attach_frames`` frames beyond its ends) within ``attach_m`` of its smoothed (beyond its
   ends, extrapolated) position; a track is kept when it has
   at least ``min_detections`` detections. A Rauch-Tung-Striebel smoother over all of its detections
   (:func:`pvhdet.tracking.kalman.rts_smooth`) gives its positions, also at the frames of the
   sequence where it had none (gaps filled, score 0 there).

Ids are 1, 2, ... in order of the tracks' first frame (then of their first position, x then y).
Only positions, scores and times are used.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import pairwise

import numpy as np

from pvhdet.tracking.association import assign, assign_beneficial, associate
from pvhdet.tracking.kalman import ConstantVelocityKalman, MotionModel, batch_transition
from pvhdet.tracking.tracker import Detections, Tracker, TrackPoint

REVERSE_VELOCITY = np.diag([1.0, 1.0, -1.0, -1.0])  # a state in reversed time -> forward time


@dataclass
class _Tracklet:
    """The detections of one person, by step (the index of a frame in the sequence)."""

    filter: ConstantVelocityKalman | None  # while tracked: the filter, predicted to the current frame
    steps: list[int] = field(default_factory=list)  # increasing; gaps where the person was missed
    xy: list[np.ndarray] = field(default_factory=list)  # (2,) metres each
    scores: list[float] = field(default_factory=list)
    detections: list[int] = field(default_factory=list)  # index of each detection within its frame


class OfflineTracker(Tracker):
    """Global association, smoothing and gap filling over a whole sequence (module docstring).

    Units: ``min_score`` drops weaker detections; ``gate`` / ``link_gate`` squared Mahalanobis
    distances (chi-square, 2 / 4 dof); ``gate_m`` / ``link_gate_m`` metres; frames counted in
    the sequence's frames (not frame numbers); ``link_cost`` / ``gap_cost`` negative
    log-likelihood units; ``accel_std`` (m/s^2), ``measurement_std`` (m) and ``velocity_std``
    (m/s) the Kalman model of :mod:`pvhdet.tracking.kalman`, shared by all three passes.

    Defaults were chosen on Wildtrack's annotations perturbed like a detector
    (tests/tracking/perturbed.py, seeds 0, 1 and 3), on plateaus: ``gate`` 9.21-25 and
    ``gate_m`` 1.5-2 m, ``velocity_std`` 1-2 m/s, ``accel_std`` 0.3-0.4 m/s^2 (0.2: up to -0.03
    IDF1), ``max_gap_frames`` 8-16 and ``max_coast_frames`` 3-6 score within 0.002 IDF1 of each
    other. ``link_gate`` 50 is far looser than a chi-square level (18.47 keeps 99.9 %): the
    annotations' motion is heavy-tailed (a median |acceleration| of 0.5 m/s^2, 1 % above
    3.7 m/s^2): 18.47 with ``link_cost`` 10 (the first defaults) refused true links, -0.005
    IDF1 and 12 more ID switches. ``link_cost`` 20 (10: -0.004; 30-50: -0.001 to -0.003).
    ``link_nu`` 30 with ``link_gate_m`` 2.5 m (the Gaussian cost with 1.5 m before): +0.0037
    [+0.0005, +0.0070] IDF1 over seeds 0-4 (paired t; chosen on 0 and 1, where ``link_nu`` 20-50
    and a cap of 2.5-3 m are within 0.0013 of each other; +0.003 to +0.004 on each of seeds 2-4),
    5 fewer ID switches a seed; at 15 cm noise +0.000 / +0.007 (seeds 0, 1); noise-free -0.003.
    With the Gaussian cost, 2.5 m gave -0.009 (the README's first measure) to +0.001 (seeds 0
    and 1, the current other defaults). Before, with the Gaussian cost, a cap of 1 m depended on
    the noise: at 10 cm detection noise +0.0045 +- 0.0039 IDF1 over seeds 0-4 (chosen on 0 and 1; +0.009, 0.000, +0.001 on the other
    three), but at 15 cm -0.004 and -0.007 (seeds 0, 1) with more ID switches, and -0.008 (seed 0)
    with ``measurement_std`` 0.15; 0.75 m: -0.011 at 10 cm (seed 0). ``gap_cost`` 2.3 is
    ``-ln 0.1``: each missing frame costs what a 10 % miss rate makes it unlikely. The first
    default, 1.0, let long gaps link two people: one who left the annotated area and another who
    came in near that spot a few frames later (on the noise-free annotations IDF1 0.949 -> 0.964);
    on the perturbed case +0.006 on seeds 0 and 1 (chosen on them), +0.009, +0.004, +0.003 on
    seeds 2-4, ID switches within noise (-8 to +4 per seed); 3.0 is within 0.001 of it. What moved IDF1 (seed 0): the
    forward-backward agreement (+0.012, 76 fewer ID switches), tracklets with a known velocity
    assigned first (+0.011, 25 fewer), a ``gate_m`` of 1.5 m instead of 1 m (+0.005; for the online tracker +0.025), coasting at all
    (``max_coast_frames`` 0: -0.06); attaching the short tracklets' detections at ``attach_m``
    0.5 m (seeds 0 and 3: +0.003 IDF1, +0.006 MOTA, 5 more ID switches), and up to
    ``attach_frames`` 4 frames beyond a track's ends at ``attach_m`` 0.75 m instead of 1 frame at
    0.5 m: +0.0072 IDF1 and +0.017 MOTA over seeds 0-4 (chosen on 0 and 1: 3-5 frames and
    0.75-1 m are within 0.0005 there; +0.006 to +0.008 on each of seeds 2-4), but 5-10 more ID
    switches per seed; at 15 cm noise +0.010 / +0.007 IDF1 (seeds 0, 1), noise-free +0.002.
    These detections are people whose track ends, missed for a frame or two, seen once more: the
    forward-backward agreement cuts such a detection off (a newborn track's backward step cannot
    reach that far), and before, with one frame, most of them were lost.

    :class:`Tracker`'s contract: ``step`` only collects frames (no points); ``finish`` tracks
    them all, returns every point and starts a new sequence.
    """

    online = False

    def __init__(
        self,
        min_score: float = 0.4,
        gate: float = 16.0,
        gate_m: float = 1.5,
        max_coast_frames: int = 3,
        max_gap_frames: int = 8,
        link_gate: float = 50.0,
        link_gate_m: float = 2.5,
        link_nu: float = 30.0,
        link_cost: float = 20.0,
        gap_cost: float = 2.3,
        min_tracklet: int = 2,
        min_detections: int = 2,
        attach_frames: int = 4,
        attach_m: float = 0.75,
        accel_std: float = 0.3,
        measurement_std: float = 0.1,
        velocity_std: float = 1.5,
    ) -> None:
        if not (gate >= 0 and gate_m >= 0 and link_gate >= 0 and link_gate_m >= 0 and gap_cost >= 0 and link_nu > 0):
            raise ValueError("gate, gate_m, link_gate, link_gate_m and gap_cost must be >= 0, link_nu > 0")
        if min(max_coast_frames, max_gap_frames, attach_frames) < 0 or min(min_tracklet, min_detections) < 1:
            raise ValueError("max_coast_frames, max_gap_frames and attach_frames must be >= 0, min_tracklet and min_detections >= 1")
        self.min_score = min_score
        self.gate = gate
        self.gate_m = gate_m
        self.max_coast_frames = max_coast_frames
        self.max_gap_frames = max_gap_frames
        self.link_gate = link_gate
        self.link_gate_m = link_gate_m
        self.link_nu = link_nu
        self.link_cost = link_cost
        self.gap_cost = gap_cost
        self.min_tracklet = min_tracklet
        self.min_detections = min_detections
        self.attach_frames = attach_frames
        self.attach_m = attach_m
        self.motion = MotionModel(accel_std, measurement_std, velocity_std)
        self.reset()

    def reset(self) -> None:
        self._frames: list[Detections] = []
        self._time_s: float | None = None

    def step(self, detections: Detections) -> list[TrackPoint]:
        self._check_time(detections)
        keep = detections.scores >= self.min_score
        self._frames.append(Detections(detections.frame, detections.time_s, detections.xy[keep], detections.scores[keep]))
        return []

    def finish(self) -> list[TrackPoint]:
        frames, self._frames, self._time_s = self._frames, [], None
        if not frames:
            return []
        times = np.array([d.time_s for d in frames])  # (F,) seconds
        tracklets = self._agreed_tracklets(frames)
        short = [t for t in tracklets if len(t.steps) < self.min_tracklet]
        tracklets = [t for t in tracklets if len(t.steps) >= self.min_tracklet]
        tracks = [self._joined([tracklets[i] for i in chain]) for chain in self._link(tracklets, times)]
        tracks = self._attached(tracks, short, frames, times)
        points = [self._smoothed(t, frames, times) for t in tracks if len(t.steps) >= self.min_detections]
        order = sorted(range(len(points)), key=lambda k: points[k][0][:3])  # first step, then x, then y
        out = [TrackPoint(frames[s].frame, rank + 1, x, y, score) for rank, k in enumerate(order) for s, x, y, score in points[k]]
        return sorted(out, key=lambda p: (p.frame, p.track_id))

    def _attached(self, tracks: list[_Tracklet], short: list[_Tracklet], frames: list[Detections], times: np.ndarray) -> list[_Tracklet]:
        """The tracks with the detections of the ``short`` tracklets added where they fit: at a
        step where a track has no detection, from ``attach_frames`` steps before its first to as
        many after its last, within ``attach_m`` of the track's smoothed (or, beyond its ends, extrapolated)
        position; one detection per track and step, nearest first (the Hungarian method per step).
        The short tracklets left over are returned as tracks of their own."""
        loose: dict[int, list[tuple[int, int]]] = {}  # step -> (index in short, position in it)
        for k, t in enumerate(short):
            for n, step in enumerate(t.steps):
                loose.setdefault(step, []).append((k, n))
        wanted: dict[int, list[tuple[int, np.ndarray]]] = {}  # step -> (track, expected position)
        for i, t in enumerate(tracks):
            first, last = t.steps[0], t.steps[-1]
            lo, hi = max(first - self.attach_frames, 0), min(last + self.attach_frames, len(frames) - 1)
            means = self._span_means(t, times)
            have = set(t.steps)
            for step in range(lo, hi + 1):
                if step in have or step not in loose:
                    continue
                k = min(max(step, first), last) - first  # the nearest smoothed state
                wanted.setdefault(step, []).append((i, means[k, :2] + means[k, 2:] * (times[step] - times[first + k])))
        taken: set[tuple[int, int]] = set()
        for step, asks in wanted.items():
            cands = loose[step]
            expected = np.array([a[1] for a in asks])  # A x 2
            found = np.array([short[k].xy[n] for k, n in cands])  # C x 2
            dist = np.linalg.norm(expected[:, None] - found[None], axis=-1)
            for r, c in assign(dist, dist <= self.attach_m):
                i, (k, n) = asks[r][0], cands[c]
                t = tracks[i]
                at = int(np.searchsorted(t.steps, step))
                t.steps.insert(at, step), t.xy.insert(at, short[k].xy[n]), t.scores.insert(at, short[k].scores[n])
                t.detections.insert(at, short[k].detections[n])
                taken.add((k, n))
        return tracks + [t for k, t in enumerate(short) if not any((k, n) in taken for n in range(len(t.steps)))]

    @staticmethod
    def _joined(chain: list[_Tracklet]) -> _Tracklet:
        """One tracklet of a chain of linked tracklets (in time order)."""
        t = _Tracklet(None)
        for part in chain:
            t.steps += part.steps
            t.xy += part.xy
            t.scores += part.scores
            t.detections += part.detections
        return t

    # -- pass 1 ---------------------------------------------------------------------------------

    def _new(self, step: int, xy: np.ndarray, score: float, index: int) -> _Tracklet:
        t = _Tracklet(self.motion.filter(xy))
        t.steps.append(step), t.xy.append(xy), t.scores.append(score), t.detections.append(index)
        return t

    def _agreed_tracklets(self, frames: list[Detections]) -> list[_Tracklet]:
        """Pass 1: the tracklets of :meth:`_tracklets` run forward in time and backward in time,
        cut wherever the two disagree: a detection keeps its successor only if the backward pass
        gives it the same one. Sorted by first frame."""
        n = len(frames)
        backward_frames = [Detections(d.frame, -d.time_s, d.xy, d.scores) for d in reversed(frames)]
        successor: dict[tuple[int, int], tuple[int, int]] = {}  # (step, detection) -> the next one, forward
        for t in self._tracklets(frames):
            successor.update(zip(zip(t.steps, t.detections), zip(t.steps[1:], t.detections[1:])))
        agreed: dict[tuple[int, int], tuple[int, int]] = {}
        for t in self._tracklets(backward_frames):
            nodes = [(n - 1 - s, d) for s, d in zip(t.steps, t.detections)]  # back in forward steps
            agreed.update((b, a) for a, b in pairwise(nodes) if successor.get(b) == a)
        has_predecessor = set(agreed.values())
        out = []
        for step, det in enumerate(frames):
            for d in range(len(det.xy)):
                if (step, d) in has_predecessor:
                    continue
                t = _Tracklet(None)
                node: tuple[int, int] | None = (step, d)
                while node is not None:
                    s, k = node
                    t.steps.append(s), t.xy.append(frames[s].xy[k]), t.scores.append(float(frames[s].scores[k])), t.detections.append(k)
                    node = agreed.get(node)
                out.append(t)
        return out

    def _tracklets(self, frames: list[Detections]) -> list[_Tracklet]:
        """Frame to frame tracklets, in order of their first frame."""
        done: list[_Tracklet] = []
        active: list[_Tracklet] = []  # detected within the last max_coast_frames + 1 frames
        for step, det in enumerate(frames):
            if step:
                for t in active:
                    t.filter.predict(det.time_s - frames[step - 1].time_s)
            kept: dict[int, int] = {}  # index in active -> detection index
            free = np.ones(len(det.xy), dtype=bool)
            for established in (True, False):  # tracklets with a known velocity first
                rows = [r for r, t in enumerate(active) if (len(t.steps) > 1) == established]
                cols = np.flatnonzero(free)
                for r, c in associate([active[r].filter for r in rows], det.xy[cols], self.gate, self.gate_m):
                    kept[rows[r]] = int(cols[c])
                    free[cols[c]] = False
            extended, taken = [], set(kept.values())
            for r, t in enumerate(active):
                if r in kept:
                    c = kept[r]
                    t.filter.update(det.xy[c])
                    t.steps.append(step), t.xy.append(det.xy[c]), t.scores.append(float(det.scores[c])), t.detections.append(c)
                    extended.append(t)
                elif step - t.steps[-1] <= self.max_coast_frames and len(t.steps) > 1:
                    extended.append(t)
                else:
                    done.append(t)
            extended += [self._new(step, det.xy[c], float(det.scores[c]), c) for c in range(len(det.xy)) if c not in taken]
            active = extended
        return sorted(done + active, key=lambda t: t.steps[0])

    # -- pass 2 ---------------------------------------------------------------------------------

    def _link(self, tracklets: list[_Tracklet], times: np.ndarray) -> list[list[int]]:
        """Pass 2: chains of tracklet indices, each in time order; every tracklet in one chain."""
        n = len(tracklets)
        forward = [self._forward_end(t, times) for t in tracklets]  # the state at the last detection
        end_mean = np.array([f[0] for f in forward]).reshape(n, 4)
        end_cov = np.array([f[1] for f in forward]).reshape(n, 4, 4)
        backward = [self._backward_start(t, times) for t in tracklets]  # forward-time state at the first detection
        start_mean = np.array([b[0] for b in backward]).reshape(n, 4)
        start_cov = np.array([b[1] for b in backward]).reshape(n, 4, 4)
        first = np.array([t.steps[0] for t in tracklets], dtype=np.int64)
        last = np.array([t.steps[-1] for t in tracklets], dtype=np.int64)
        # Candidate pairs: j starts after i ends, within max_gap_frames, and their positions,
        # each moved at its own velocity to the middle of the gap, within link_gate_m.
        gap = first[None, :] - last[:, None] - 1  # n x n missing frames between them
        dt = times[first][None, :] - times[last][:, None]  # n x n seconds
        half = dt[..., None] / 2
        apart = np.linalg.norm(
            end_mean[:, None, :2] + end_mean[:, None, 2:] * half - start_mean[None, :, :2] + start_mean[None, :, 2:] * half, axis=-1
        )
        i, j = np.nonzero((gap >= 0) & (gap <= self.max_gap_frames) & (apart <= self.link_gate_m))
        d2, nll = self._link_costs(end_mean[i], end_cov[i], start_mean[j], start_cov[j], dt[i, j])
        cost, allowed = np.zeros((n, n)), np.zeros((n, n), dtype=bool)
        cost[i, j] = nll + self.gap_cost * gap[i, j]
        allowed[i, j] = d2 <= self.link_gate
        following = dict(assign_beneficial(cost, allowed, self.link_cost))
        has_previous = set(following.values())
        chains = []
        for k in range(n):
            if k in has_previous:
                continue
            chain = [k]
            while chain[-1] in following:
                chain.append(following[chain[-1]])
            chains.append(chain)
        return chains

    def _forward_end(self, t: _Tracklet, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The state at the tracklet's last detection given all of its detections (filtered)."""
        kf = self.motion.filter(t.xy[0])
        for k in range(1, len(t.steps)):
            kf.predict(times[t.steps[k]] - times[t.steps[k - 1]])
            kf.update(t.xy[k])
        return kf.mean, kf.cov

    def _backward_start(self, t: _Tracklet, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The state at the tracklet's first detection given all of its detections: the filter run
        backward in time (reversed time, so velocities flip), returned in forward time."""
        kf = self.motion.filter(t.xy[-1])
        for k in range(len(t.steps) - 2, -1, -1):
            kf.predict(times[t.steps[k + 1]] - times[t.steps[k]])
            kf.update(t.xy[k])
        return REVERSE_VELOCITY @ kf.mean, REVERSE_VELOCITY @ kf.cov @ REVERSE_VELOCITY

    def _link_costs(self, m_end: np.ndarray, p_end: np.ndarray, m_start: np.ndarray, p_start: np.ndarray, dt: np.ndarray) -> np.ndarray:
        """Per candidate link (K of them): (``d2``, the Student t negative log-likelihood
        ``(link_nu + 4) ln(1 + d2 / link_nu) + ln det``, 4 dof) that the end state (K x 4, K x 4 x 4)
        and the start state, ``dt`` (K,) seconds later, are one person, both predicted to the
        middle of the gap. ``link_nu`` -> inf gives the Gaussian's ``d2 + ln det``."""
        f1, q1 = batch_transition(dt / 2, self.motion.accel_std)
        f2, q2 = batch_transition(-dt / 2, self.motion.accel_std)
        delta = np.einsum("kij,kj->ki", f1, m_end) - np.einsum("kij,kj->ki", f2, m_start)  # K x 4
        cov = f1 @ p_end @ f1.transpose(0, 2, 1) + q1 + f2 @ p_start @ f2.transpose(0, 2, 1) + q2  # K x 4 x 4
        d2 = np.einsum("ki,ki->k", delta, np.linalg.solve(cov, delta[..., None])[..., 0])
        return d2, (self.link_nu + 4) * np.log1p(d2 / self.link_nu) + np.linalg.slogdet(cov)[1]

    # -- pass 3 ---------------------------------------------------------------------------------

    def _span_means(self, track: _Tracklet, times: np.ndarray) -> np.ndarray:
        """The smoothed states (S x 4) of a track at every step from its first to its last
        detection (S steps; the steps without a detection are filled by the smoother)."""
        first, last = track.steps[0], track.steps[-1]
        xy = np.full((last - first + 1, 2), np.nan)  # metres, NaN where not detected
        xy[np.array(track.steps) - first] = track.xy
        return self.motion.smooth(times[first : last + 1], xy)[0]

    def _smoothed(self, track: _Tracklet, frames: list[Detections], times: np.ndarray) -> list[tuple]:
        """(step, x, y, score) of a track at every step from its first to its last detection."""
        first, last = track.steps[0], track.steps[-1]
        scores = np.zeros(last - first + 1)
        scores[np.array(track.steps) - first] = track.scores
        means = self._span_means(track, times)
        return [(first + k, float(m[0]), float(m[1]), float(scores[k])) for k, m in enumerate(means)]
