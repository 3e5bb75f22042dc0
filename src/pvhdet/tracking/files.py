"""Result files of detection and tracking: ``detections.csv`` / ``.json`` (``pvhdet predict``'s
output, the tracker's input) and ``tracks.csv`` / ``.json`` (``pvhdet track``'s output).

::

    detections.csv   frame,x_m,y_m,grid_x,grid_y,score    one detection a line; a frame without
                                                          detections has no line
    detections.json  [{"frame": f, "detections": [{"x_m", "y_m", "grid_x", "grid_y", "score"}, ...]}, ...]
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
from collections.abc import Iterable, Iterator
from pathlib import Path

import numpy as np

from pvhdet.atomic import atomic_path
from pvhdet.errors import DatasetError
from pvhdet.geometry import WorldGrid
from pvhdet.tracking.tracker import Detections, TrackPoint

DETECTIONS_HEADER = ("frame", "x_m", "y_m", "grid_x", "grid_y", "score")
TRACKS_HEADER = ("frame", "track_id", "x_m", "y_m", "score")


def write_detections(out: Path | str, frames: list[int], xys: list[np.ndarray], scores: list[np.ndarray], grid: WorldGrid) -> int:
    """Write ``detections.csv`` and ``detections.json`` into ``out``: per frame ``frames[i]`` its
    detections ``xys[i]`` (N x 2 world metres) with ``scores[i]`` (N), and their continuous
    positionID-grid coordinates on ``grid``. Every frame gets a JSON record (an empty one too).
    Returns the number of detections."""
    out = Path(out)
    records, lines = [], [",".join(DETECTIONS_HEADER)]
    for frame, xy, score in zip(frames, xys, scores):
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        cells = grid.cell_from_world(xy)
        dets = [
            {
                "x_m": round(float(p[0]), 4),
                "y_m": round(float(p[1]), 4),
                "grid_x": round(float(c[0]), 2),
                "grid_y": round(float(c[1]), 2),
                "score": round(float(s), 4),
            }
            for p, c, s in zip(xy, cells, np.asarray(score, dtype=np.float64).reshape(-1))
        ]
        records.append({"frame": int(frame), "detections": dets})
        lines += [f"{int(frame)},{d['x_m']:.4f},{d['y_m']:.4f},{d['grid_x']:.2f},{d['grid_y']:.2f},{d['score']:.4f}" for d in dets]
    with atomic_path(out / "detections.json") as tmp:
        tmp.write_text(json.dumps(records, indent=1))
    with atomic_path(out / "detections.csv") as tmp:
        tmp.write_text("\n".join(lines) + "\n")
    return len(lines) - 1


def read_detections(path: Path | str, frame_rate: float, frames: Iterable[int] | None = None) -> list[Detections]:
    """The detections of ``path``, one :class:`Detections` per frame, sorted by frame.

    A frame's time is ``frame / frame_rate`` seconds (the dataset layout's ``frame_rate``, frame
    numbers per second). Frames without detections have
    no line in the file, so pass the sequence's ``frames`` for them to appear, empty; the result
    covers those and every frame of the file. The grid columns are checked but not returned.
    """
    path = Path(path)
    rows: dict[int, list[tuple[float, float, float]]] = {int(f): [] for f in (() if frames is None else frames)}
    for line, fields in _csv_rows(path, DETECTIONS_HEADER):
        frame = _integer(fields[0], "frame", path, line)
        x, y, _, _, score = (_number(v, n, path, line) for v, n in zip(fields[1:], DETECTIONS_HEADER[1:]))
        rows.setdefault(frame, []).append((x, y, score))
    result = []
    for frame in sorted(rows):
        table = np.array(rows[frame], dtype=np.float64).reshape(-1, 3)  # N x (x, y, score)
        result.append(Detections(frame, frame / frame_rate, table[:, :2], table[:, 2]))
    return result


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
    for line, fields in _csv_rows(path, TRACKS_HEADER):
        frame = _integer(fields[0], "frame", path, line)
        track_id = _integer(fields[1], "track_id", path, line)
        x, y, score = (_number(v, n, path, line) for v, n in zip(fields[2:], TRACKS_HEADER[2:]))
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


def _csv_rows(path: Path, header: tuple[str, ...]) -> Iterator[tuple[int, list[str]]]:
    """(line number, fields) of every non-blank data line of ``path``, after checking its header."""
    try:
        text = path.read_text()
    except (OSError, ValueError) as exc:  # ValueError: bad UTF-8
        raise DatasetError(path, f"cannot read file ({exc.__class__.__name__}: {exc})") from None
    lines = text.splitlines()
    first = lines[0] if lines else ""
    if tuple(f.strip() for f in first.split(",")) != header:
        raise DatasetError(path, f"line 1: expected the header {','.join(header)!r}, got {first!r}")
    for line, raw in enumerate(lines[1:], start=2):
        if not raw.strip():
            continue
        fields = raw.split(",")
        if len(fields) != len(header):
            raise DatasetError(path, f"line {line}: expected {len(header)} fields ({','.join(header)}), got {len(fields)}")
        yield line, fields


def _integer(text: str, name: str, path: Path, line: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise DatasetError(path, f"line {line}: {name} must be an integer, got {text!r}") from None
    if value < 0:
        raise DatasetError(path, f"line {line}: {name} must be >= 0, got {value}")
    return value


def _number(text: str, name: str, path: Path, line: int) -> float:
    try:
        value = float(text)
    except ValueError:
        raise DatasetError(path, f"line {line}: {name} must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise DatasetError(path, f"line {line}: {name} must be finite, got {text!r}")
    return value


def _json_integer(value: object, where: str, path: Path) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or value < 0:
        raise DatasetError(path, f"{where} must be an integer >= 0, got {value!r}")
    return value


def _json_number(value: object, where: str, path: Path) -> float:
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
        raise DatasetError(path, f"{where} must be a finite number, got {value!r}")
    return float(value)
