"""The detections files: ``detections.csv`` / ``.json`` (what ``pvhdet predict``, ``test`` and
``video`` write, what ``pvhdet track`` reads) and the frame rate stored beside them.

::

    detections.csv   frame,x_m,y_m,grid_x,grid_y,score    one detection a line; a frame without
                                                          detections has no line
    detections.json  [{"frame": f, "detections": [{"x_m", "y_m", "grid_x", "grid_y", "score"}, ...]}, ...]
    frame_rate.txt   one number: frame numbers per second of the frames above (written when known)

Positions are world metres, ``grid_x`` / ``grid_y`` continuous positionID-grid cells. The writer
rounds positions and scores to 4 decimals (0.1 mm) and writes atomically
(:mod:`pvhdet.atomic`). Every malformed file raises :class:`pvhdet.errors.DatasetError` (a
``ValueError``) naming the file and, for CSV, the line.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from pathlib import Path
from typing import NamedTuple

import numpy as np

from pvhdet.atomic import atomic_path
from pvhdet.errors import DatasetError
from pvhdet.geometry import WorldGrid
from pvhdet.textfile import csv_rows, integer_field, number_field

DETECTIONS_HEADER = ("frame", "x_m", "y_m", "grid_x", "grid_y", "score")
FRAME_RATE_FILE = "frame_rate.txt"


class FrameDetections(NamedTuple):
    """The detections of one frame as read from a file."""

    frame: int
    xy: np.ndarray  # N x 2 world metres, float64
    scores: np.ndarray  # N, detector confidence, float64


def write_detections(
    out: Path | str, frames: list[int], xys: list[np.ndarray], scores: list[np.ndarray], grid: WorldGrid, frame_rate: float | None = None
) -> int:
    """Write ``detections.csv`` and ``detections.json`` into ``out``: per frame ``frames[i]`` its
    detections ``xys[i]`` (N x 2 world metres) with ``scores[i]`` (N), and their continuous
    positionID-grid coordinates on ``grid``. Every frame gets a JSON record (an empty one too).
    A known ``frame_rate`` (frame numbers per second) goes to ``frame_rate.txt``, so a tracker
    of the file needs no dataset. Returns the number of detections."""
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
    if frame_rate is not None:
        with atomic_path(out / FRAME_RATE_FILE) as tmp:
            tmp.write_text(f"{float(frame_rate)!r}\n")
    return len(lines) - 1


def read_detections(path: Path | str, frames: Iterable[int] | None = None) -> list[FrameDetections]:
    """The detections of ``path`` (a ``detections.csv``), one record per frame, sorted by frame.

    Frames without detections have no line in the file, so pass the sequence's ``frames`` for
    them to appear, empty; the result covers those and every frame of the file. The grid columns
    are checked but not returned.
    """
    path = Path(path)
    rows: dict[int, list[tuple[float, float, float]]] = {int(f): [] for f in (() if frames is None else frames)}
    for line, fields in csv_rows(path, DETECTIONS_HEADER):
        frame = integer_field(fields[0], "frame", path, line)
        x, y, _, _, score = (number_field(v, n, path, line) for v, n in zip(fields[1:], DETECTIONS_HEADER[1:]))
        rows.setdefault(frame, []).append((x, y, score))
    result = []
    for frame in sorted(rows):
        table = np.array(rows[frame], dtype=np.float64).reshape(-1, 3)  # N x (x, y, score)
        result.append(FrameDetections(frame, table[:, :2], table[:, 2]))
    return result


def stored_frame_rate(detections_csv: Path | str) -> float | None:
    """The frame rate in the ``frame_rate.txt`` beside ``detections_csv`` (frame numbers per
    second), or None when there is none; DatasetError naming the file when it is malformed."""
    path = Path(detections_csv).parent / FRAME_RATE_FILE
    if not path.is_file():
        return None
    try:
        text = path.read_text().strip()
        rate = float(text)
    except (OSError, ValueError) as exc:  # ValueError: bad UTF-8 or not a number
        raise DatasetError(path, f"expected one number, frame numbers per second ({exc.__class__.__name__}: {exc})") from None
    if not (math.isfinite(rate) and rate > 0):
        raise DatasetError(path, f"the frame rate must be a positive number of frame numbers per second, got {text!r}")
    return rate
