"""Where a tracker's errors on the perturbed Wildtrack case come from (a diagnostic, not a test).

``python -m tests.tracking.errors <wildtrack root> [--seeds 0 1] [--tracker offline|online|nearest] [--noise-free]``
tracks the case of :mod:`tests.tracking.perturbed` and, with the detections' true identities
(which the tracker never sees), splits its misses and false positives by cause. Per frame, the
tracker's points are matched to the annotated people (Hungarian, 1 m; TrackEval's own matching,
which prefers to continue earlier matches, counts a few more):

- a missed person was **detected** (the tracker had the detection and left it out) or
  **dropped** (the perturbation removed it, and no track filled the frame), each at the first,
  a middle or the last frame of the person's annotated track;
- a false positive is a point **filled** in a gap (score 0) or a **detected** one;
- an identity switch is an **annotated jump**, a **swap** or a **track ended**
  (:func:`switch_causes`).

``--noise-free`` tracks the annotations themselves (nothing dropped, moved or added).

Beside it, the **identity oracle**: the same detections linked by their true identities (false
positives left out) and smoothed by the tracker's own motion model
(:meth:`pvhdet.tracking.kalman.MotionModel.smooth`): what a perfect association of these detections scores.
Prints a table; ``--out`` writes it as JSON.
"""

from __future__ import annotations

import argparse
import json
from collections import Counter
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.table import Table

from pvhdet.tracking import NearestNeighbourTracker, OfflineTracker, OnlineTracker, TrackPoint, frame_tracks, mot_metrics
from pvhdet.tracking.association import assign
from pvhdet.tracking.kalman import MotionModel
from pvhdet.tracking.tracker import Detections
from tests.tracking.perturbed import perturbed_with_identities, wildtrack_truth

TRACKERS = {"offline": OfflineTracker, "online": OnlineTracker, "nearest": NearestNeighbourTracker}
MATCH_M = 1.0  # the MOT match distance


def oracle_points(detections: list[Detections], identities: list[np.ndarray], motion: MotionModel) -> list[TrackPoint]:
    """Every true person's detections as one track, smoothed under ``motion`` over the frames from
    its first to its last detection."""
    times = np.array([d.time_s for d in detections])
    steps: dict[int, list[tuple[int, np.ndarray]]] = {}
    for step, (d, ids) in enumerate(zip(detections, identities)):
        for xy, pid in zip(d.xy, ids):
            if pid >= 0:
                steps.setdefault(int(pid), []).append((step, xy))
    points = []
    for pid, seen in steps.items():
        first, last = seen[0][0], seen[-1][0]
        xy = np.full((last - first + 1, 2), np.nan)  # metres, NaN where not detected
        for step, p in seen:
            xy[step - first] = p
        means = motion.smooth(times[first : last + 1], xy)[0]
        points += [TrackPoint(detections[first + k].frame, pid, float(s[0]), float(s[1]), 1.0) for k, s in enumerate(means)]
    return points


def error_causes(truth: dict, detections: list[Detections], identities: list[np.ndarray], points: list[TrackPoint]) -> dict[str, int]:
    """The module docstring's split of the misses and false positives, counted."""
    span: dict[int, tuple[int, int]] = {}
    for frame in sorted(truth):
        for pid in truth[frame][0]:
            first, _ = span.get(int(pid), (frame, frame))
            span[int(pid)] = (first, frame)
    by_frame: dict[int, list[TrackPoint]] = {}
    for p in points:
        by_frame.setdefault(p.frame, []).append(p)
    counts: Counter = Counter()
    for d, ids in zip(detections, identities):
        person_id, xy = truth[d.frame]
        found = by_frame.get(d.frame, [])
        pred = np.array([(p.x_m, p.y_m) for p in found]).reshape(-1, 2)
        dist = np.linalg.norm(xy[:, None] - pred[None], axis=-1) if len(pred) and len(xy) else np.zeros((len(xy), len(pred)))
        matched = assign(dist, dist <= MATCH_M)
        hit_people, hit_points = {r for r, _ in matched}, {c for _, c in matched}
        detected = set(ids[ids >= 0].tolist())
        for k, pid in enumerate(person_id.tolist()):
            if k in hit_people:
                continue
            first, last = span[pid]
            where = "first" if d.frame == first else "last" if d.frame == last else "middle"
            counts[f"missed, {'detected' if pid in detected else 'dropped'}, {where} frame"] += 1
        for c, p in enumerate(found):
            if c not in hit_points:
                counts[f"false positive, {'filled' if p.score == 0 else 'detected'}"] += 1
    return dict(sorted(counts.items()))


def switch_causes(truth: dict, points: list[TrackPoint], jump_m: float = 1.5) -> dict[str, int]:
    """The identity switches of ``points``, counted by cause. Per frame, the annotated people are
    matched to the points within ``MATCH_M`` (Hungarian on distance, a person's previous track
    preferred, as CLEAR MOT does); a switch is a person matched to another track than at their
    previous match: an **annotated jump** where the person moved more than ``jump_m`` per frame
    since then (no tracker of walking people follows that), else a **swap** where the previous
    track has a point in this frame (it went on with someone else), else a **track ended**."""
    tracks = frame_tracks(points)
    last: dict[int, tuple[int, np.ndarray, int]] = {}  # person -> (track, position, frame index)
    counts: Counter = Counter()
    for step, frame in enumerate(sorted(truth)):
        person_id, xy = truth[frame]
        if frame not in tracks or not len(xy):
            continue
        ids, pred = tracks[frame]
        dist = np.linalg.norm(xy[:, None] - pred[None], axis=-1)  # people x points
        continuing = np.array([[pid in last and last[pid][0] == t for t in ids.tolist()] for pid in person_id.tolist()])
        for r, c in assign(dist - 1e3 * continuing, dist <= MATCH_M):  # a person's previous track first
            pid, track = int(person_id[r]), int(ids[c])
            if pid in last and last[pid][0] != track:
                previous, where, at = last[pid]
                moved = np.linalg.norm(xy[r] - where) / (step - at)
                counts["annotated jump" if moved > jump_m else "swap" if previous in ids else "track ended"] += 1
            last[pid] = (track, xy[r], step)
    return dict(sorted(counts.items()))


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("root", type=Path, help="the Wildtrack folder (annotations_positions, calibrations)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--tracker", choices=sorted(TRACKERS), default="offline")
    parser.add_argument("--noise-free", action="store_true", help="the annotations themselves: nothing dropped, moved or added")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args(argv)
    truth = wildtrack_truth(args.root)
    frames = sorted(truth)
    exact = {"drop": 0.0, "noise_m": 0.0, "false_per_frame": 0} if args.noise_free else {}
    result = {}
    for seed in args.seeds:
        detections, identities = perturbed_with_identities(truth, seed, **exact)
        points = TRACKERS[args.tracker]().track(detections)
        scores = mot_metrics(truth, frame_tracks(points), frames=frames)
        oracle = mot_metrics(truth, frame_tracks(oracle_points(detections, identities, OfflineTracker().motion)), frames=frames)
        result[seed] = {
            "tracker": {k: scores[k] for k in ("IDF1", "MOTA", "IDSW", "FN", "FP")},
            "identity_oracle": {k: oracle[k] for k in ("IDF1", "MOTA", "IDSW", "FN", "FP")},
            "causes": error_causes(truth, detections, identities, points),
            "switches": switch_causes(truth, points),
        }
    table = Table(title=f"tracker={args.tracker} on perturbed Wildtrack annotations: errors by cause")
    table.add_column("")
    for seed in args.seeds:
        table.add_column(f"seed {seed}", justify="right")
    for key in ("IDF1", "MOTA", "IDSW", "FN", "FP"):
        table.add_row(key, *(f"{result[s]['tracker'][key]:.4g}" for s in args.seeds))
    for key in ("IDF1", "MOTA"):
        table.add_row(f"identity oracle {key}", *(f"{result[s]['identity_oracle'][key]:.4g}" for s in args.seeds))
    for part in ("causes", "switches"):
        for cause in sorted({c for r in result.values() for c in r[part]}):
            name = cause if part == "causes" else f"ID switch, {cause}"
            table.add_row(name, *(str(result[s][part].get(cause, 0)) for s in args.seeds))
    Console().print(table)
    if args.out:
        args.out.write_text(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
