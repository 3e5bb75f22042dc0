"""Ground-plane multi-object tracking of BEV detections and its MOT metrics.

``detections.csv`` (``pvhdet predict``) -> :func:`read_detections` -> :class:`KalmanTracker`
-> :class:`TrackPoint` list -> ``tracks.csv`` / ``tracks.json``, scored against ground truth by
:func:`mot_metrics` (HOTA, MOTA, IDF1, ... at 1 m ground distance)::

    frames = read_detections("detections.csv", index.layout.frame_rate, index.frames)
    points = KalmanTracker().track(frames)
    write_tracks_csv("tracks.csv", points)
    gt = {f: (index.annotation(f).person_id, index.annotation(f).xy) for f in index.frames}
    scores = mot_metrics(gt, frame_tracks(points), frames=index.frames)
"""

from pvhdet.tracking.files import read_detections, read_tracks_csv, read_tracks_json, write_tracks_csv, write_tracks_json
from pvhdet.tracking.kalman import ConstantVelocityKalman
from pvhdet.tracking.metrics import frame_tracks, mot_metrics
from pvhdet.tracking.tracker import Detections, KalmanTracker, Tracker, TrackPoint

__all__ = [
    "ConstantVelocityKalman",
    "Detections",
    "KalmanTracker",
    "TrackPoint",
    "Tracker",
    "frame_tracks",
    "mot_metrics",
    "read_detections",
    "read_tracks_csv",
    "read_tracks_json",
    "write_tracks_csv",
    "write_tracks_json",
]
