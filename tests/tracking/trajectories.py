"""Hand-made trajectories for the tracker tests: frames of detected positions, and who is who."""

from __future__ import annotations

import numpy as np

from pvhdet.tracking import Detections, TrackPoint


def sequence(*frames: list[tuple[float, float]], dt: float = 0.5, scores: list[list[float]] | None = None) -> list[Detections]:
    """Frames 0, 1, 2, ... at ``dt`` seconds apart, each a list of detected (x, y), score 1."""
    return [
        Detections(f, f * dt, np.array(xy, np.float64).reshape(-1, 2), np.ones(len(xy)) if scores is None else scores[f])
        for f, xy in enumerate(frames)
    ]


def ids_by_frame(points: list[TrackPoint]) -> dict[int, dict[int, tuple[float, float]]]:
    """{frame: {track_id: (x, y)}}"""
    out: dict[int, dict[int, tuple[float, float]]] = {}
    for p in points:
        out.setdefault(p.frame, {})[p.track_id] = (p.x_m, p.y_m)
    return out


def owner(points: list[TrackPoint], people: dict[str, list[tuple[float, float]]], frame: int, track_id: int) -> str:
    """The person whose position at ``frame`` is nearest to track ``track_id``'s point there."""
    xy = ids_by_frame(points)[frame][track_id]
    return min(people, key=lambda name: np.hypot(*np.subtract(people[name][frame], xy)))
