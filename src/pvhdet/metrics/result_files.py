"""Result files in the community's reference format, and their evaluation with :class:`MODA`.

Format (MVDet's ``gt.txt`` / ``test.txt``, read by its CLEAR_MOD tools): plain text, one detection
per line, ``frame x y`` separated by whitespace, where x, y are the (ix, iy) node indices of the
annotation grid (2.5 cm positionID grid: ``positionID = ix + nx * iy``). MVDet writes integers.
A frame without detections has no line, so the format cannot list an empty frame: pvhdet writes
the evaluated frames beside it (``frames.txt``, one frame number per line), which
:func:`evaluate_files` accepts so that an empty frame is scored as empty.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from pvhdet.errors import DatasetError
from pvhdet.geometry import WorldGrid
from pvhdet.metrics.moda import MODA


def _grid_unit(value: float, decimals: int) -> str:
    """A grid coordinate as text: an integer when it is a node (within 1e-6), else ``decimals`` places."""
    nearest = round(value)
    return str(int(nearest)) if abs(value - nearest) < 1e-6 else f"{value:.{decimals}f}"


def write_reference(path: Path | str, frames: Sequence[int], xys: Sequence[np.ndarray], grid: WorldGrid, decimals: int = 3) -> None:
    """Write ``xys[i]`` (N x 2 world metres) of frame ``frames[i]`` as ``frame ix iy`` lines.

    ``grid`` is the annotation (positionID) grid; x, y are continuous grid coordinates, not
    clipped onto it: integers at the nodes (annotated positions), else with ``decimals`` places
    (0.001 grid unit = 0.025 mm), so that scoring the file gives the numbers of scoring the
    positions themselves. The reference tools read them as floats (MVDet itself writes predictions
    truncated to integers, TrackTacular writes floats).
    """
    if len(frames) != len(xys):
        raise ValueError(f"got {len(frames)} frames but {len(xys)} position arrays")
    lines = []
    for frame, xy in zip(frames, xys):
        xy = np.asarray(xy, dtype=np.float64)
        if xy.ndim != 2 or xy.shape[1] != 2 or not np.isfinite(xy).all():
            raise ValueError(f"positions of frame {frame} must be finite N x 2 metres, got shape {xy.shape}")
        ij = grid.cell_from_world(xy)  # N x 2 (ix, iy), continuous
        lines += [f"{int(frame)} {_grid_unit(ix, decimals)} {_grid_unit(iy, decimals)}\n" for ix, iy in ij]
    Path(path).write_text("".join(lines))


def write_frames(path: Path | str, frames: Sequence[int]) -> None:
    """Write the evaluated frame numbers, one per line."""
    Path(path).write_text("".join(f"{int(f)}\n" for f in frames))


def read_frames(path: Path | str) -> list[int]:
    """Read a frame list written by :func:`write_frames`; DatasetError naming the file and line."""
    path = Path(path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise DatasetError(path, f"cannot read frame list ({exc.__class__.__name__}: {exc})") from None
    frames = []
    for number, line in enumerate(text.splitlines(), start=1):
        if line.strip():
            if not line.strip().isdigit():
                raise DatasetError(path, f"line {number}: expected a frame number, got {line.strip()!r}")
            frames.append(int(line))
    return frames


def read_reference(path: Path | str) -> dict[int, np.ndarray]:
    """Read a ``frame x y`` file -> {frame: N x 2 float64 positions in grid units}.

    Blank lines are ignored. Raises DatasetError (a ValueError) naming the file and line for a line that is not
    three numbers, a non-integer frame, or a non-finite position.
    """
    path = Path(path)
    points: dict[int, list[tuple[float, float]]] = {}
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise DatasetError(path, f"cannot read result file ({exc.__class__.__name__}: {exc})") from None
    for number, line in enumerate(text.splitlines(), start=1):
        fields = line.split()
        if not fields:
            continue
        try:
            if len(fields) != 3:
                raise ValueError(f"expected 3 fields 'frame x y', got {len(fields)}")
            frame, x, y = (float(field) for field in fields)
            if not frame.is_integer():
                raise ValueError(f"frame {fields[0]} is not an integer")
            if not (np.isfinite(x) and np.isfinite(y)):
                raise ValueError("position is not finite")
        except ValueError as err:
            raise DatasetError(path, f"line {number}: {err}: {line.strip()!r}") from None
        points.setdefault(int(frame), []).append((x, y))
    return {frame: np.asarray(xy, dtype=np.float64) for frame, xy in points.items()}


def evaluate_files(
    pred_path: Path | str,
    gt_path: Path | str,
    frames_path: Path | str | None = None,
    cell: float = 0.025,
    threshold_m: float = 0.5,
    compat: str | None = None,
) -> dict[str, float]:
    """MODA, MODP, precision, recall (percent) and tp, fp, fn, n_gt of a result file against gt,
    plus ``frames`` (evaluated) and ``pred_frames_without_gt``.

    Default: the evaluated frames are those of ``frames_path`` when given (a frame list written
    beside gt.txt; a frame there without lines in either file is an empty frame), else every frame
    of either file; predictions in a frame without ground truth are false positives. With a
    frame list, a line of either file in a frame not on the list raises DatasetError (the files do
    not belong together). ``compat="mvdetr"`` / ``"mvdet"``: the reference evaluator's frames and
    rules (see :mod:`pvhdet.metrics.moda`), from the two files alone. Matching runs in grid units
    with the threshold ``threshold_m / cell`` (20 for 0.5 m at 2.5 cm), as the reference tools
    do, so pairs exactly at the threshold are decided on exact integers.
    """
    preds, gts = read_reference(pred_path), read_reference(gt_path)
    if frames_path is not None:
        if compat is not None:
            raise ValueError("frames=<file> is for the default mode; the compat modes read only the two files, as the reference tools do")
        frames = read_frames(frames_path)
        for path, points in ((pred_path, preds), (gt_path, gts)):
            extra = sorted(set(points) - set(frames))
            if extra:
                raise DatasetError(path, f"frames {extra[:5]}{'...' if len(extra) > 5 else ''} are not in the frame list {frames_path}")
    else:
        frames = sorted(set(preds) | set(gts))
    empty = np.zeros((0, 2))
    metric = MODA(threshold_m=threshold_m / cell, compat=compat)
    metric.update([preds.get(frame, empty) for frame in frames], [gts.get(frame, empty) for frame in frames], frame_ids=frames)
    scores = {name: value.item() for name, value in metric.compute().items()}
    return scores | {"frames": len(metric.frame_rows()), "pred_frames_without_gt": len(set(preds) - set(gts))}
