"""Ground-plane multi-object tracking of BEV detections and its MOT metrics.

Per-frame :class:`Detections` (positions, scores, time) -> a :class:`Tracker` ->
:class:`TrackPoint` list -> ``tracks.csv`` / ``tracks.json``, scored against ground truth by
:func:`mot_metrics` (HOTA, MOTA, IDF1, ... at 1 m ground distance, through TrackEval). The
trackers share one contract (:class:`Tracker`): :class:`OfflineTracker` sees the whole sequence
(``pvhdet track``), :class:`OnlineTracker` one frame at a time (``pvhdet video``) and
:class:`NearestNeighbourTracker`, without a motion model, is the floor both are measured against::

    points = OfflineTracker().track(frames)        # frames: list[Detections], time increasing
    write_tracks_csv("tracks.csv", points)
    scores = mot_metrics(gt, frame_tracks(points), frames=[d.frame for d in frames])

The detections files they are read from are :mod:`pvhdet.data.detections`.
"""

from pvhdet.tracking.files import read_tracks_csv, read_tracks_json, write_tracks_csv, write_tracks_json
from pvhdet.tracking.kalman import ConstantVelocityKalman, rts_smooth
from pvhdet.tracking.metrics import frame_tracks, mot_metrics
from pvhdet.tracking.nearest import NearestNeighbourTracker
from pvhdet.tracking.offline import OfflineTracker
from pvhdet.tracking.online import OnlineTracker
from pvhdet.tracking.tracker import Detections, Tracker, TrackPoint

__all__ = [
    "ConstantVelocityKalman",
    "Detections",
    "NearestNeighbourTracker",
    "OfflineTracker",
    "OnlineTracker",
    "TrackPoint",
    "Tracker",
    "frame_tracks",
    "mot_metrics",
    "read_tracks_csv",
    "read_tracks_json",
    "rts_smooth",
    "write_tracks_csv",
    "write_tracks_json",
]
