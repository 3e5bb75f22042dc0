"""The tracks files, ``pvhdet track``'s and ``pvhdet video``'s output (the detections files, their
input, are :mod:`pvhdet.data.detections`).

::

    tracks.csv       frame,track_id,x_m,y_m,score         one track point a line
    tracks.json      [{"frame": f, "tracks": [{"track_id": i, "x_m": x, "y_m": y, "score": s}, ...]}, ...]

Positions are world metres. The writers round positions and scores to 4 decimals (0.1 mm), as
``detections.csv`` does, and write atomically (:mod:`pvhdet.atomic`). Blank lines in a CSV are
ignored. Every malformed file raises :class:`pvhdet.errors.DatasetError` (a ``ValueError``)
naming the file and, for CSV, the line.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from pathlib import Path

from pvhdet.atomic import atomic_path
from pvhdet.errors import DatasetError
from pvhdet.textfile import csv_rows, integer_field, number_field
from pvhdet.tracking.tracker import TrackPoint

TRACKS_HEADER = ("frame", "track_id", "x_m", "y_m", "score")


def write_tracks_csv(path: Path | str, points: Iterable[TrackPoint]) -> None:
    """Write ``points`` to ``path`` as ``tracks.csv``, in the given order."""
    lines = [",".join(TRACKS_HEADER)]
    lines += [f"{p.frame},{p.track_id},{p.x_m:.4f},{p.y_m:.4f},{p.score:.4f}" for p in points]
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(lines) + "\n")


def read_tracks_csv(path: Path | str) -> list[TrackPoint]:
    """The track points of a ``tracks.csv``, in file order."""
    path = Path(path)
    points = []
    for line, fields in csv_rows(path, TRACKS_HEADER):
        frame = integer_field(fields[0], "frame", path, line)
        track_id = integer_field(fields[1], "track_id", path, line)
        x, y, score = (number_field(v, n, path, line) for v, n in zip(fields[2:], TRACKS_HEADER[2:]))
        points.append(TrackPoint(frame, track_id, x, y, score))
    return points


def write_tracks_json(path: Path | str, points: Iterable[TrackPoint], frames: Iterable[int] | None = None) -> None:
    """Write ``points`` to ``path`` as ``tracks.json``: one record per frame, sorted by frame, its
    tracks sorted by id. The records cover ``frames`` (those without tracks have an empty list)
    and every frame of ``points``."""
    by_frame: dict[int, list[TrackPoint]] = {int(f): [] for f in (() if frames is None else frames)}
    for p in points:
        by_frame.setdefault(p.frame, []).append(p)
    records = [
        {
            "frame": frame,
            "tracks": [
                {"track_id": p.track_id, "x_m": round(p.x_m, 4), "y_m": round(p.y_m, 4), "score": round(p.score, 4)}
                for p in sorted(by_frame[frame], key=lambda p: p.track_id)
            ],
        }
        for frame in sorted(by_frame)
    ]
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(records, indent=1))


def read_tracks_json(path: Path | str) -> list[TrackPoint]:
    """The track points of a ``tracks.json``, in file order."""
    path = Path(path)
    try:
        records = json.loads(path.read_text())
    except (OSError, ValueError) as exc:  # ValueError: bad JSON or bad UTF-8
        raise DatasetError(path, f"cannot read JSON ({exc.__class__.__name__}: {exc})") from None
    if not isinstance(records, list):
        raise DatasetError(path, "expected a list of {frame, tracks} records at top level")
    points = []
    for r, record in enumerate(records):
        where = f"record {r}"
        if not isinstance(record, dict) or not isinstance(record.get("tracks"), list):
            raise DatasetError(path, f"{where}: expected {{'frame': int, 'tracks': [...]}}")
        frame = _json_integer(record.get("frame"), f"{where}: frame", path)
        for t, track in enumerate(record["tracks"]):
            where = f"record {r} (frame {frame}), track {t}"
            if not isinstance(track, dict):
                raise DatasetError(path, f"{where}: expected {{'track_id', 'x_m', 'y_m', 'score'}}")
            track_id = _json_integer(track.get("track_id"), f"{where}: track_id", path)
            x, y, score = (_json_number(track.get(k), f"{where}: {k}", path) for k in ("x_m", "y_m", "score"))
            points.append(TrackPoint(frame, track_id, x, y, score))
    return points


def _json_integer(value: object, where: str, path: Path) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or value < 0:
        raise DatasetError(path, f"{where} must be an integer >= 0, got {value!r}")
    return value


def _json_number(value: object, where: str, path: Path) -> float:
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
        raise DatasetError(path, f"{where} must be a finite number, got {value!r}")
    return float(value)
